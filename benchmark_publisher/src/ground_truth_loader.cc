#include "benchmark_publisher/ground_truth_loader.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace benchmark_publisher {
namespace {

// Quaternions in the files carry 5-6 decimals; a larger deviation means wrong columns.
constexpr double kQuaternionNormTolerance = 0.05;

std::string trim(const std::string& text) {
  const auto begin = text.find_first_not_of(" \t\r\n");
  if (begin == std::string::npos) return "";
  const auto end = text.find_last_not_of(" \t\r\n");
  return text.substr(begin, end - begin + 1);
}

std::vector<std::string> splitCommas(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream stream(line);
  std::string field;
  while (std::getline(stream, field, ',')) fields.push_back(trim(field));
  // A trailing comma (the estimator's CSV style) leaves no field behind getline; an explicit
  // empty last field would be a malformed line and is caught by the number parser.
  return fields;
}

std::vector<std::string> splitWhitespace(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream stream(line);
  std::string field;
  while (stream >> field) fields.push_back(field);
  return fields;
}

bool parseFiniteDouble(const std::string& token, double* value) {
  if (token.empty()) return false;
  errno = 0;
  char* end = nullptr;
  *value = std::strtod(token.c_str(), &end);
  return errno == 0 && end == token.c_str() + token.size() && std::isfinite(*value);
}

bool isUnsignedInteger(const std::string& token) {
  if (token.empty()) return false;
  for (char c : token) {
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  }
  return true;
}

// CSV stamps are integer nanoseconds (a decimal one is taken as seconds); split them so no
// precision is lost before the division. TUM stamps are seconds.
bool parseTime(const std::string& token, bool integer_is_nanoseconds, double* seconds) {
  if (integer_is_nanoseconds && isUnsignedInteger(token)) {
    errno = 0;
    const long long nanoseconds = std::strtoll(token.c_str(), nullptr, 10);
    if (errno != 0) return false;
    *seconds = static_cast<double>(nanoseconds / 1000000000LL) +
               static_cast<double>(nanoseconds % 1000000000LL) * 1e-9;
    return true;
  }
  return parseFiniteDouble(token, seconds);
}

bool parseValues(const std::vector<std::string>& fields, std::size_t count,
                 bool integer_time_is_nanoseconds, std::vector<double>* values) {
  values->resize(count);
  for (std::size_t i = 1; i < count; ++i) {
    if (!parseFiniteDouble(fields[i], &(*values)[i])) return false;
  }
  return parseTime(fields[0], integer_time_is_nanoseconds, &(*values)[0]);
}

// Parses one data line into `sample`; returns an empty string or the reason it was rejected.
std::string parseLine(const std::string& line, GroundTruthFormat format, bool expect_velocity,
                      GroundTruthSample* sample) {
  std::vector<double> values;
  if (format == GroundTruthFormat::kEurocCsv) {
    const auto fields = splitCommas(line);
    const std::size_t needed = expect_velocity ? 11 : 8;
    if (fields.size() < needed) {
      return "expected at least " + std::to_string(needed) + " comma-separated fields, got " +
             std::to_string(fields.size());
    }
    if (!parseValues(fields, needed, true, &values)) return "non-numeric, NaN or infinite field";
    sample->position = Eigen::Vector3d(values[1], values[2], values[3]);
    sample->orientation = Eigen::Quaterniond(values[4], values[5], values[6], values[7]);
    if (expect_velocity) sample->velocity = Eigen::Vector3d(values[8], values[9], values[10]);
  } else {
    const auto fields = splitWhitespace(line);
    if (fields.size() != 8) {
      return "expected 8 fields (t tx ty tz qx qy qz qw), got " + std::to_string(fields.size());
    }
    if (!parseValues(fields, 8, false, &values)) return "non-numeric, NaN or infinite field";
    sample->position = Eigen::Vector3d(values[1], values[2], values[3]);
    sample->orientation = Eigen::Quaterniond(values[7], values[4], values[5], values[6]);
  }
  sample->time = values[0];
  const double norm = sample->orientation.norm();
  if (std::abs(norm - 1.0) > kQuaternionNormTolerance) {
    return "quaternion norm " + std::to_string(norm) + " is not 1";
  }
  sample->orientation.normalize();
  return "";
}

bool isDataLine(const std::string& line) { return !line.empty() && line[0] != '#'; }

}  // namespace

const char* formatName(GroundTruthFormat format) {
  return format == GroundTruthFormat::kEurocCsv ? "EuRoC CSV" : "TUM text";
}

std::string resolveGroundTruthPath(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code error;
  if (fs::is_regular_file(path, error)) return path;
  std::vector<std::string> tried{path};
  const fs::path original(path);
  const std::string extension = original.extension().string();
  if (extension == ".csv" || extension == ".txt") {
    fs::path alternative = original;
    alternative.replace_extension(extension == ".csv" ? ".txt" : ".csv");
    if (fs::is_regular_file(alternative, error)) return alternative.string();
    tried.push_back(alternative.string());
  }
  std::string message = "ground-truth file not found, tried:";
  for (const auto& candidate : tried) message += " '" + candidate + "'";
  throw GroundTruthError(message);
}

GroundTruthFile loadGroundTruthFile(const std::string& path) {
  std::ifstream stream(path);
  if (!stream) throw GroundTruthError("cannot open ground-truth file '" + path + "'");
  std::vector<std::string> lines;
  for (std::string line; std::getline(stream, line);) lines.push_back(trim(line));
  if (stream.bad()) throw GroundTruthError("error while reading ground-truth file '" + path + "'");

  GroundTruthFile result;
  result.path = path;
  bool format_known = false;
  for (std::size_t index = 0; index < lines.size(); ++index) {
    const std::string& line = lines[index];
    if (!isDataLine(line)) continue;
    if (!format_known) {
      // The first data line fixes the format and, for CSV, whether velocities are present.
      result.format = line.find(',') != std::string::npos ? GroundTruthFormat::kEurocCsv
                                                          : GroundTruthFormat::kTum;
      result.has_velocity =
          result.format == GroundTruthFormat::kEurocCsv && splitCommas(line).size() >= 11;
      format_known = true;
    }
    GroundTruthSample sample;
    std::string problem = parseLine(line, result.format, result.has_velocity, &sample);
    if (problem.empty() && !result.samples.empty() && sample.time <= result.samples.back().time) {
      problem = "time " + std::to_string(sample.time) + " is not after the previous sample";
    }
    if (!problem.empty()) {
      ++result.skipped_line_count;
      if (result.skipped_line_messages.size() < kMaxSkippedLineMessages) {
        result.skipped_line_messages.push_back(path + ":" + std::to_string(index + 1) + ": " +
                                               problem);
      }
      continue;
    }
    result.samples.push_back(sample);
  }
  if (result.samples.empty()) {
    std::string message = "ground-truth file '" + path + "' holds no valid sample";
    if (!result.skipped_line_messages.empty()) {
      message += " (" + std::to_string(result.skipped_line_count) +
                 " lines rejected, first: " + result.skipped_line_messages.front() + ")";
    }
    throw GroundTruthError(message);
  }
  return result;
}

}  // namespace benchmark_publisher
