// Test helper: reproducible random poses and vectors.
#pragma once

#include "vins_estimator/so3.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <random>

namespace vins_estimator {
namespace testing_support {

inline void writeVector(const Eigen::Vector3d& v, double* out) {
  for (int i = 0; i < 3; ++i) out[i] = v(i);
}
// Eigen's coeffs() order x, y, z, w.
inline void writeQuaternion(const Eigen::Quaterniond& q_in, double* out) {
  const Eigen::Quaterniond q = q_in.normalized();
  out[0] = q.x();
  out[1] = q.y();
  out[2] = q.z();
  out[3] = q.w();
}

class RandomState {
 public:
  explicit RandomState(unsigned seed) : rng_(seed) {}

  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }
  Eigen::Vector3d vector(double scale) {
    return Eigen::Vector3d(uniform(-scale, scale), uniform(-scale, scale), uniform(-scale, scale));
  }
  Eigen::Quaterniond rotation(double max_angle = M_PI) {
    Eigen::Vector3d axis = vector(1.0);
    while (axis.norm() < 1e-3) axis = vector(1.0);
    return expQuaternion(axis.normalized() * uniform(0.0, max_angle));
  }
  // Writes [p, q(x y z w)] into `pose`.
  void pose(double position_scale, double max_angle, double* pose_out) {
    writeVector(vector(position_scale), pose_out);
    writeQuaternion(rotation(max_angle), pose_out + 3);
  }

 private:
  std::mt19937 rng_;
};

inline void writePose(const Eigen::Vector3d& p, const Eigen::Quaterniond& q, double* pose) {
  writeVector(p, pose);
  writeQuaternion(q, pose + 3);
}

}  // namespace testing_support
}  // namespace vins_estimator
