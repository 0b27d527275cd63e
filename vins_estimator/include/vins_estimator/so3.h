// Rotation helpers shared by the preintegration and the factors: skew matrices, the SO(3)
// exponential / logarithm on Hamilton quaternions (Eigen), their right Jacobians, and the
// quaternion product matrices. All allocation-free; header-only so they inline into Evaluate().
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace vins_estimator {

// [v]x such that [v]x * w = v.cross(w).
template <typename Derived>
Eigen::Matrix<typename Derived::Scalar, 3, 3> skewSymmetric(const Eigen::MatrixBase<Derived>& v) {
  Eigen::Matrix<typename Derived::Scalar, 3, 3> m;
  m << typename Derived::Scalar(0), -v(2), v(1),  //
      v(2), typename Derived::Scalar(0), -v(0),   //
      -v(1), v(0), typename Derived::Scalar(0);
  return m;
}

// Exp: rotation vector -> unit quaternion (exact, with a Taylor branch near zero).
inline Eigen::Quaterniond expQuaternion(const Eigen::Vector3d& theta) {
  const double angle_sq = theta.squaredNorm();
  double real, imag_scale;
  if (angle_sq < 1e-16) {
    real = 1.0 - angle_sq / 8.0;
    imag_scale = 0.5 - angle_sq / 48.0;
  } else {
    const double angle = std::sqrt(angle_sq);
    real = std::cos(0.5 * angle);
    imag_scale = std::sin(0.5 * angle) / angle;
  }
  return Eigen::Quaterniond(real, imag_scale * theta.x(), imag_scale * theta.y(),
                            imag_scale * theta.z());
}

// Log: unit quaternion -> rotation vector with angle in [0, pi] (q and -q give the same result).
inline Eigen::Vector3d logQuaternion(const Eigen::Quaterniond& q_in) {
  const Eigen::Quaterniond q = q_in.w() < 0.0 ? Eigen::Quaterniond(-q_in.coeffs()) : q_in;
  const double imag_norm = q.vec().norm();
  if (imag_norm < 1e-10) {
    // angle / sin(angle / 2) -> 2 / w (1 + |v|^2 / (6 w^2)) for a tiny imaginary part.
    return (2.0 / q.w()) * (1.0 + imag_norm * imag_norm / (6.0 * q.w() * q.w())) * q.vec();
  }
  const double angle = 2.0 * std::atan2(imag_norm, q.w());
  return (angle / imag_norm) * q.vec();
}

// Right Jacobian of SO(3): Exp(theta + d) ~= Exp(theta) Exp(Jr(theta) d).
inline Eigen::Matrix3d rightJacobianSO3(const Eigen::Vector3d& theta) {
  const double angle_sq = theta.squaredNorm();
  const Eigen::Matrix3d K = skewSymmetric(theta);
  if (angle_sq < 1e-10) return Eigen::Matrix3d::Identity() - 0.5 * K + K * K / 6.0;
  const double angle = std::sqrt(angle_sq);
  return Eigen::Matrix3d::Identity() - (1.0 - std::cos(angle)) / angle_sq * K +
         (angle - std::sin(angle)) / (angle_sq * angle) * K * K;
}

// Inverse right Jacobian: Log(Exp(theta) Exp(d)) ~= theta + Jr^-1(theta) d.
inline Eigen::Matrix3d inverseRightJacobianSO3(const Eigen::Vector3d& theta) {
  const double angle_sq = theta.squaredNorm();
  const Eigen::Matrix3d K = skewSymmetric(theta);
  if (angle_sq < 1e-10) return Eigen::Matrix3d::Identity() + 0.5 * K + K * K / 12.0;
  const double angle = std::sqrt(angle_sq);
  const double coeff =
      1.0 / angle_sq - (1.0 + std::cos(angle)) / (2.0 * angle * std::sin(angle));
  return Eigen::Matrix3d::Identity() + 0.5 * K + coeff * K * K;
}

// Quaternion product as matrices on [w, x, y, z] vectors: p (x) q = L(p) q = R(q) p.
inline Eigen::Matrix4d quaternionLeftMatrix(const Eigen::Quaterniond& p) {
  Eigen::Matrix4d m;
  m(0, 0) = p.w();
  m.block<1, 3>(0, 1) = -p.vec().transpose();
  m.block<3, 1>(1, 0) = p.vec();
  m.block<3, 3>(1, 1) = p.w() * Eigen::Matrix3d::Identity() + skewSymmetric(p.vec());
  return m;
}

inline Eigen::Matrix4d quaternionRightMatrix(const Eigen::Quaterniond& q) {
  Eigen::Matrix4d m;
  m(0, 0) = q.w();
  m.block<1, 3>(0, 1) = -q.vec().transpose();
  m.block<3, 1>(1, 0) = q.vec();
  m.block<3, 3>(1, 1) = q.w() * Eigen::Matrix3d::Identity() - skewSymmetric(q.vec());
  return m;
}

// Vector-part blocks of L and R: d(2 vec(p (x) [1, d/2]))/dd and d(2 vec([1, d/2] (x) q))/dd.
inline Eigen::Matrix3d quaternionLeftVectorBlock(const Eigen::Quaterniond& p) {
  return p.w() * Eigen::Matrix3d::Identity() + skewSymmetric(p.vec());
}
inline Eigen::Matrix3d quaternionRightVectorBlock(const Eigen::Quaterniond& q) {
  return q.w() * Eigen::Matrix3d::Identity() - skewSymmetric(q.vec());
}

}  // namespace vins_estimator
