#include "vins_estimator/odometry_covariance.h"

#include "vins_estimator/so3.h"

namespace vins_estimator {

namespace {
using Jacobian6x15 = Eigen::Matrix<double, 6, kImuStateSize>;
}  // namespace

OdometryCovariance odometryCovariance(const BodyState& state, const StateCovariance& covariance,
                                      const TwistConvention& twist) {
  OdometryCovariance out;
  // Pose [p; dphi] = [I 0; 0 R] [dp; dtheta].
  Jacobian6x15 J_pose = Jacobian6x15::Zero();
  J_pose.block<3, 3>(0, kOffsetP).setIdentity();
  J_pose.block<3, 3>(3, kOffsetR) = state.R;
  out.pose = J_pose * covariance * J_pose.transpose();

  // Twist [v; w] with w = gyro - bg.
  Jacobian6x15 J_twist = Jacobian6x15::Zero();
  if (twist.linear_in_body_frame) {
    // v_b = R^T v; with R -> R Exp(dtheta): v_b -> v_b + [v_b]x dtheta.
    const Eigen::Vector3d v_body = state.R.transpose() * state.v;
    J_twist.block<3, 3>(0, kOffsetR) = skewSymmetric(v_body);
    J_twist.block<3, 3>(0, kOffsetV) = state.R.transpose();
  } else {
    J_twist.block<3, 3>(0, kOffsetV).setIdentity();
  }
  J_twist.block<3, 3>(3, kOffsetBg) = -Eigen::Matrix3d::Identity();
  out.twist = J_twist * covariance * J_twist.transpose();
  if (twist.has_angular_rate) {
    out.twist.block<3, 3>(3, 3).diagonal().array() +=
        twist.gyro_noise_sigma * twist.gyro_noise_sigma;
  } else {
    out.twist.block<3, 3>(3, 0).setZero();
    out.twist.block<3, 3>(0, 3).setZero();
    out.twist.block<3, 3>(3, 3) = kUnknownVariance * Eigen::Matrix3d::Identity();
  }
  // Exactly symmetric (the products round differently on either side of the diagonal).
  out.pose = 0.5 * (out.pose + out.pose.transpose()).eval();
  out.twist = 0.5 * (out.twist + out.twist.transpose()).eval();
  return out;
}

OdometryCovariance unknownCovariance() {
  OdometryCovariance out;
  out.pose.diagonal().setConstant(kUnknownVariance);
  out.twist.diagonal().setConstant(kUnknownVariance);
  return out;
}

OdometryCovariance attitudeOnlyCovariance(double tilt_sigma, const TwistConvention& twist) {
  OdometryCovariance out;
  out.pose.diagonal() << kUnknownVariance, kUnknownVariance, kUnknownVariance,
      tilt_sigma * tilt_sigma, tilt_sigma * tilt_sigma, kUnknownVariance;
  out.twist.diagonal().head<3>().setConstant(kUnknownVariance);
  const double rate_variance =
      twist.has_angular_rate ? twist.gyro_noise_sigma * twist.gyro_noise_sigma : kUnknownVariance;
  out.twist.diagonal().tail<3>().setConstant(rate_variance);
  return out;
}

}  // namespace vins_estimator
