// ResultWriter: the exact vins_result_no_loop.csv line format, parse-back, truncation, errors.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "vins_estimator/output/result_writer.h"

namespace vins_estimator {
namespace {

std::string tempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("vins_result_writer_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

BodyState makeState(double px, double py, double pz, const Eigen::Quaterniond& q, double vx,
                    double vy, double vz) {
  BodyState s;
  s.p = Eigen::Vector3d(px, py, pz);
  s.R = q.normalized().toRotationMatrix();
  s.v = Eigen::Vector3d(vx, vy, vz);
  return s;
}

// Splits on ','; the trailing comma yields a last empty field.
std::vector<std::string> splitFields(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream in(line);
  std::string field;
  while (std::getline(in, field, ',')) fields.push_back(field);
  if (!line.empty() && line.back() == ',') fields.push_back("");
  return fields;
}

TEST(ResultWriter, LineHasTheOriginalFormat) {
  const Eigen::Quaterniond q(0.8, -0.36, 0.48, 0.0);
  const BodyState s = makeState(1.234567891, -2.5, 0.000004, q, 0.1, -0.000006, 12.345678);
  const std::string line = ResultWriter::formatLine(1403715273262142976LL, s);
  const std::string expected =
      "1403715273262142976,1.23457,-2.50000,0.00000,0.80000,-0.36000,0.48000,0.00000,"
      "0.10000,-0.00001,12.34568,";
  std::printf("  figure: formatted line matches the reference = %d (threshold 1)\n",
              line == expected ? 1 : 0);
  EXPECT_EQ(line, expected);
}

TEST(ResultWriter, QuaternionIsWrittenWFirst) {
  // The orientation (w, x, y, z) = (0.6, 0, 0.8, 0), held as a rotation matrix.
  const BodyState s = makeState(0, 0, 0, Eigen::Quaterniond(0.6, 0.0, 0.8, 0.0), 0, 0, 0);
  const std::vector<std::string> f = splitFields(ResultWriter::formatLine(7, s));
  ASSERT_EQ(f.size(), 12u);
  EXPECT_EQ(f[4], "0.60000");
  EXPECT_EQ(f[5], "0.00000");
  EXPECT_EQ(f[6], "0.80000");
  EXPECT_EQ(f[7], "0.00000");
}

TEST(ResultWriter, WrittenFileParsesBack) {
  const std::string path = tempPath("parse.csv");
  std::vector<std::pair<int64_t, BodyState>> written;
  {
    ResultWriter writer(path);
    for (int i = 0; i < 50; ++i) {
      const double a = 0.1 * i;
      const Eigen::Quaterniond q(Eigen::AngleAxisd(a, Eigen::Vector3d(1, 2, 3).normalized()));
      const BodyState s = makeState(std::sin(a) * 3.0, std::cos(a) - 1.0, 0.01 * i, q,
                                    -0.5 * a, 0.25, std::sin(3 * a));
      const int64_t stamp = 1600000000000000000LL + 50000000LL * i + 123;
      ASSERT_TRUE(writer.write(stamp, s));
      written.emplace_back(stamp, s);
    }
    EXPECT_EQ(writer.linesWritten(), 50u);
  }
  std::ifstream in(path);
  std::string line;
  size_t row = 0;
  double max_error = 0.0;
  while (std::getline(in, line)) {
    ASSERT_LT(row, written.size());
    const std::vector<std::string> f = splitFields(line);
    ASSERT_EQ(f.size(), 12u) << line;
    EXPECT_TRUE(f[11].empty()) << "a trailing comma ends the line: " << line;
    EXPECT_EQ(std::stoll(f[0]), written[row].first);
    const BodyState& s = written[row].second;
    const double expected[10] = {s.p.x(), s.p.y(), s.p.z(), s.orientation().w(), s.orientation().x(),
                                 s.orientation().y(), s.orientation().z(), s.v.x(), s.v.y(), s.v.z()};
    for (int k = 0; k < 10; ++k) {
      max_error = std::max(max_error, std::abs(std::stod(f[k + 1]) - expected[k]));
    }
    ++row;
  }
  EXPECT_EQ(row, written.size());
  std::printf("  figure: parse-back max error = %.2e (threshold 5.1e-06)\n", max_error);
  EXPECT_LE(max_error, 5.1e-6);  // half a unit of the 5th decimal, plus rounding
  std::filesystem::remove(path);
}

TEST(ResultWriter, TruncatesAnExistingFile) {
  const std::string path = tempPath("truncate.csv");
  {
    std::ofstream old(path);
    old << "stale line from a previous run\nanother\n";
  }
  {
    ResultWriter writer(path);
    ASSERT_TRUE(writer.write(42, BodyState{}));
  }
  std::ifstream in(path);
  std::string first, second;
  std::getline(in, first);
  EXPECT_EQ(first, "42,0.00000,0.00000,0.00000,1.00000,0.00000,0.00000,0.00000,0.00000,0.00000,"
                   "0.00000,");
  EXPECT_FALSE(std::getline(in, second)) << "old content survived: " << second;
  std::filesystem::remove(path);
}

TEST(ResultWriter, UnwritablePathThrowsNamingIt) {
  const std::string path = "/nonexistent_folder_for_vins_test/vins_result_no_loop.csv";
  try {
    ResultWriter writer(path);
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

TEST(ResultWriter, DivergedValuesDoNotOverflowTheLine) {
  const BodyState s = makeState(1e300, -1e300, NAN, Eigen::Quaterniond::Identity(), 0, 0, 0);
  const std::string line = ResultWriter::formatLine(1, s);
  EXPECT_GT(line.size(), 600u);
  EXPECT_EQ(line.back(), ',');
  EXPECT_EQ(splitFields(line).size(), 12u);
}

}  // namespace
}  // namespace vins_estimator
