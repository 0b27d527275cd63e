#include "vins_estimator/output/covariance_io.h"

#include <cinttypes>
#include <cstdio>

namespace vins_estimator {

std::string covarianceCsvHeader() {
  std::string header = "# t_ns";
  for (int r = 0; r < kImuStateSize; ++r) {
    for (int c = r; c < kImuStateSize; ++c) {
      header += ",c_" + std::to_string(r) + "_" + std::to_string(c);
    }
  }
  return header;
}

std::string covarianceCsvLine(int64_t image_stamp_ns, const StateCovariance& covariance) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%" PRId64, image_stamp_ns);
  std::string line = buffer;
  for (int r = 0; r < kImuStateSize; ++r) {
    for (int c = r; c < kImuStateSize; ++c) {
      // Enough digits to invert the matrix again without losing its conditioning.
      std::snprintf(buffer, sizeof(buffer), ",%.9e", covariance(r, c));
      line += buffer;
    }
  }
  return line;
}

}  // namespace vins_estimator
