#include "vins_estimator/output/result_writer.h"

#include <cinttypes>
#include <cstdio>
#include <stdexcept>

namespace vins_estimator {

ResultWriter::ResultWriter(const std::string& path)
    : path_(path), out_(path, std::ios::out | std::ios::trunc) {
  if (!out_.is_open()) {
    throw std::runtime_error("cannot open the result file '" + path + "' for writing");
  }
}

std::string ResultWriter::formatLine(int64_t image_stamp_ns, const BodyState& state) {
  // The estimator keeps q normalized up to rounding; normalizing here keeps the file clean anyway.
  const Eigen::Quaterniond q = state.orientation();
  const auto print = [&](char* buffer, size_t size) {
    return std::snprintf(buffer, size,
                         "%" PRId64 ",%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,",
                         image_stamp_ns, state.p.x(), state.p.y(), state.p.z(), q.w(), q.x(),
                         q.y(), q.z(), state.v.x(), state.v.y(), state.v.z());
  };
  // Sized by a first pass: a diverged state can have values with hundreds of digits.
  std::string line(static_cast<size_t>(print(nullptr, 0)) + 1, '\0');
  line.resize(static_cast<size_t>(print(line.data(), line.size())));
  return line;
}

bool ResultWriter::write(int64_t image_stamp_ns, const BodyState& state) {
  out_ << formatLine(image_stamp_ns, state) << '\n';
  out_.flush();
  if (!out_.good()) return false;
  ++lines_written_;
  return true;
}

}  // namespace vins_estimator
