// The covariance log line (output/covariance_io.h): the stamp then the upper triangle, row by
// row, with the digits to rebuild the matrix.
#include "vins_estimator/output/covariance_io.h"

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

namespace vins_estimator {
namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream in(line);
  for (std::string field; std::getline(in, field, ',');) fields.push_back(field);
  return fields;
}

TEST(CovarianceIo, HeaderNamesTheUpperTriangleRowByRow) {
  const std::vector<std::string> header = split(covarianceCsvHeader());
  ASSERT_EQ(header.size(), 1u + kImuStateSize * (kImuStateSize + 1) / 2);
  EXPECT_EQ(header[0], "# t_ns");
  EXPECT_EQ(header[1], "c_0_0");
  EXPECT_EQ(header[2], "c_0_1");
  EXPECT_EQ(header[kImuStateSize + 1], "c_1_1");
  EXPECT_EQ(header.back(), "c_14_14");
}

TEST(CovarianceIo, LineRebuildsTheMatrix) {
  StateCovariance covariance;
  for (int r = 0; r < kImuStateSize; ++r) {
    for (int c = 0; c < kImuStateSize; ++c) {
      covariance(r, c) = (r == c ? 1.0 : 0.1) / (1.0 + r + c) * (r % 2 ? 1e-6 : 3.0);
    }
  }
  covariance = (0.5 * (covariance + covariance.transpose())).eval();
  const std::vector<std::string> fields = split(covarianceCsvLine(1403715273262142976, covariance));
  ASSERT_EQ(fields.size(), 1u + kImuStateSize * (kImuStateSize + 1) / 2);
  EXPECT_EQ(fields[0], "1403715273262142976");
  size_t k = 1;
  for (int r = 0; r < kImuStateSize; ++r) {
    for (int c = r; c < kImuStateSize; ++c) {
      EXPECT_NEAR(std::stod(fields[k++]), covariance(r, c), 1e-9 * std::abs(covariance(r, c)))
          << r << "," << c;
    }
  }
}

}  // namespace
}  // namespace vins_estimator
