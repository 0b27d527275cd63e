#include "vins_estimator/imu_attitude_filter.h"

#include <algorithm>
#include <cmath>

#include "vins_estimator/so3.h"

namespace vins_estimator {

namespace {
// The rotation that takes the world's z axis to the measured up direction in the body frame,
// as a body-to-world rotation with zero yaw.
Eigen::Quaterniond levelFromGravity(const Eigen::Vector3d& acc) {
  const Eigen::Quaterniond world_to_body =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), acc.normalized());
  Eigen::Quaterniond body_to_world = world_to_body.conjugate();
  // Take the yaw out (FromTwoVectors picks the shortest rotation, which may carry some).
  const Eigen::Matrix3d R = body_to_world.toRotationMatrix();
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return (Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()) * body_to_world).normalized();
}
}  // namespace

bool ImuAttitudeFilter::addImu(const ImuSample& sample) {
  if (!sample.acc.allFinite() || !sample.gyr.allFinite() || !std::isfinite(sample.t)) return false;
  if (has_time_ && sample.t <= time_) return false;
  const double acc_norm = sample.acc.norm();
  if (!orientation_ || (has_time_ && sample.t - time_ > kMaxStep)) {
    orientation_.reset();
    if (acc_norm > 0.5 * g_norm_) orientation_ = levelFromGravity(sample.acc);
    time_ = sample.t;
    has_time_ = true;
    angular_velocity_ = sample.gyr;
    deviation_ = acc_norm - g_norm_;
    return orientation_.has_value();
  }
  const double dt = sample.t - time_;
  time_ = sample.t;
  angular_velocity_ = sample.gyr;
  const double deviation = std::abs(acc_norm - g_norm_);
  const double alpha = std::min(1.0, dt / kTiltTimeConstant);
  // Signed, so that the accelerometer's white noise averages out at rest.
  deviation_ += alpha * ((acc_norm - g_norm_) - deviation_);
  // Mahony-style correction: rotating the body by gain * (a_hat x up_body) turns the predicted
  // up direction toward the measured one.
  Eigen::Vector3d rate = sample.gyr;
  if (acc_norm > 0.0 && deviation < kMaxGravityDeviation) {
    const Eigen::Vector3d up_body = orientation_->conjugate() * Eigen::Vector3d::UnitZ();
    const double weight = 1.0 - deviation / kMaxGravityDeviation;
    rate += weight / kTiltTimeConstant * (sample.acc / acc_norm).cross(up_body);
  }
  *orientation_ = (*orientation_ * expQuaternion(rate * dt)).normalized();
  return true;
}

void ImuAttitudeFilter::reset() {
  orientation_.reset();
  has_time_ = false;
  deviation_ = 0.0;
  angular_velocity_.setZero();
}

double ImuAttitudeFilter::tiltSigma() const {
  // A horizontal acceleration h changes |a| by d with (g + d)^2 = g^2 + h^2: the tilt it can hide
  // is h / g. The norm cannot tell horizontal from vertical, so this is the cautious reading.
  const double d = std::abs(deviation_);
  const double hidden_acceleration = std::sqrt(d * (2.0 * g_norm_ + d));
  return std::min(kMaxTiltSigma, std::hypot(kMinTiltSigma, hidden_acceleration / g_norm_));
}

}  // namespace vins_estimator
