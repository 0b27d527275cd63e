// The covariance of the published odometry, in the frames and order of nav_msgs/Odometry, from
// the estimator's state covariance (estimator.h: StateCovariance, [dp, dtheta, dv, dba, dbg] with
// dtheta in the body frame). ROS-free, so the algebra is tested without a roscore.
//
// Pose: x y z in the world frame, then the rotation about the world's x y z axes (a small
// rotation error taken on the left: R_true = Exp(dphi) R, dphi = R dtheta).
// Twist: the linear velocity in the world frame (the original's convention) or in the body frame
// (nav_msgs': the child frame), then the angular rate in the body frame (gyro minus its bias).
// Position and yaw are not observable in visual-inertial odometry: their variances are whatever
// the window's prior keeps, and they grow along the run; roll, pitch and the body-frame velocity
// are observable.
#pragma once

#include <Eigen/Core>

#include "vins_estimator/body_state.h"
#include "vins_estimator/estimator.h"

namespace vins_estimator {

// The variance (m^2, rad^2, (m/s)^2, (rad/s)^2) that marks a quantity as unknown: a fuser that
// reads the covariance then gives it no weight.
constexpr double kUnknownVariance = 1e6;

struct OdometryCovariance {
  Eigen::Matrix<double, 6, 6> pose = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 6> twist = Eigen::Matrix<double, 6, 6>::Zero();
};

struct TwistConvention {
  bool linear_in_body_frame = false;  // false: world frame
  // The angular rate is published (the gyro minus its bias); false: it is not, and its variance
  // is kUnknownVariance.
  bool has_angular_rate = false;
  double gyro_noise_sigma = 0.0;      // rad/s: the rate's noise on top of the bias uncertainty
};

OdometryCovariance odometryCovariance(const BodyState& state, const StateCovariance& covariance,
                                      const TwistConvention& twist);

// Nothing known: every variance kUnknownVariance (a solve that gave no covariance).
OdometryCovariance unknownCovariance();

// Before the first initialization only the attitude from the IMU is known (ImuAttitudeFilter):
// roll and pitch with `tilt_sigma` (rad) each, the rest unknown.
OdometryCovariance attitudeOnlyCovariance(double tilt_sigma, const TwistConvention& twist);

}  // namespace vins_estimator
