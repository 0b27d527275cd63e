// Yaw-pitch-roll (Z-Y-X) angles of body rotations, the parametrization of the 4-DOF pose graph:
// roll and pitch are observable from gravity, so only yaw (and position) drift.
//   R = Rz(yaw) * Ry(pitch) * Rx(roll), angles in radians.
// Templated where Ceres' autodiff needs them.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace pose_graph {

// Wraps an angle to (-pi, pi]. Works for ceres::Jet (comparisons use the scalar part).
template <typename T>
T wrapAngle(T angle) {
  const T two_pi = T(2.0 * M_PI);
  while (angle > T(M_PI)) angle -= two_pi;
  while (angle <= T(-M_PI)) angle += two_pi;
  return angle;
}

// Row-major 3x3 R = Rz(yaw) Ry(pitch) Rx(roll) into `R` (9 values).
template <typename T>
void yawPitchRollToRotation(const T& yaw, const T& pitch, const T& roll, T R[9]) {
  using std::cos;
  using std::sin;
  const T cy = cos(yaw), sy = sin(yaw);
  const T cp = cos(pitch), sp = sin(pitch);
  const T cr = cos(roll), sr = sin(roll);
  R[0] = cy * cp;
  R[1] = cy * sp * sr - sy * cr;
  R[2] = cy * sp * cr + sy * sr;
  R[3] = sy * cp;
  R[4] = sy * sp * sr + cy * cr;
  R[5] = sy * sp * cr - cy * sr;
  R[6] = -sp;
  R[7] = cp * sr;
  R[8] = cp * cr;
}

struct YawPitchRoll {
  double yaw = 0.0, pitch = 0.0, roll = 0.0;
};

inline YawPitchRoll yawPitchRollOf(const Eigen::Matrix3d& R) {
  YawPitchRoll ypr;
  ypr.yaw = std::atan2(R(1, 0), R(0, 0));
  ypr.pitch = std::atan2(-R(2, 0), std::hypot(R(0, 0), R(1, 0)));
  ypr.roll = std::atan2(R(2, 1), R(2, 2));
  return ypr;
}

inline YawPitchRoll yawPitchRollOf(const Eigen::Quaterniond& q) {
  return yawPitchRollOf(q.normalized().toRotationMatrix());
}

inline double yawOf(const Eigen::Quaterniond& q) { return yawPitchRollOf(q).yaw; }

inline Eigen::Matrix3d rotationFromYawPitchRoll(double yaw, double pitch, double roll) {
  double R[9];
  yawPitchRollToRotation(yaw, pitch, roll, R);
  return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(R);
}

inline Eigen::Matrix3d yawRotation(double yaw) {
  return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

// q with its yaw replaced by `yaw` (pitch and roll kept).
inline Eigen::Quaterniond withYaw(const Eigen::Quaterniond& q, double yaw) {
  const YawPitchRoll ypr = yawPitchRollOf(q);
  return Eigen::Quaterniond(rotationFromYawPitchRoll(yaw, ypr.pitch, ypr.roll)).normalized();
}

}  // namespace pose_graph
