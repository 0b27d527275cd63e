// Attitude from the IMU alone, for the time before the first visual-inertial initialization: a
// vehicle can level and arm on it, and nothing mistakes it for a visual fix (its position and yaw
// are published as unknown). Roll and pitch come from gravity, yaw is the integrated gyro rate
// (from 0 at the first sample). A complementary filter: the gyro is integrated, and the measured
// gravity direction pulls the tilt back with time constant kTiltTimeConstant, less so while the
// specific force is far from g (the vehicle accelerates, the accelerometer does not show gravity).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>

#include "vins_estimator/measurements.h"

namespace vins_estimator {

class ImuAttitudeFilter {
 public:
  static constexpr double kTiltTimeConstant = 1.0;  // s
  // Beyond this |specific force| - g (m/s^2) the accelerometer gives the tilt no weight.
  static constexpr double kMaxGravityDeviation = 2.0;
  // A step longer than this (s) restarts the filter from the next accelerometer reading.
  static constexpr double kMaxStep = 0.5;
  // Tilt error the filter settles to: the accelerometer bias it cannot tell from a tilt
  // (~0.1 m/s^2 on MEMS IMUs, i.e. 0.01 rad); larger while the vehicle accelerates.
  static constexpr double kMinTiltSigma = 0.01;  // rad
  static constexpr double kMaxTiltSigma = 0.5;   // rad: beyond it the tilt is as good as unknown

  explicit ImuAttitudeFilter(double g_norm = 9.81) : g_norm_(g_norm) {}

  // False for a non-finite sample or one not newer than the last: ignored.
  bool addImu(const ImuSample& sample);
  void reset();

  bool hasAttitude() const { return orientation_.has_value(); }
  // Body-to-world rotation, world z up (valid when hasAttitude()).
  const Eigen::Quaterniond& orientation() const { return *orientation_; }
  // Body rate of the last sample (rad/s; the gyro bias is unknown here).
  const Eigen::Vector3d& angularVelocity() const { return angular_velocity_; }
  double time() const { return time_; }
  // 1-sigma error of roll and pitch (rad): kMinTiltSigma plus the tilt that the recent
  // deviation of |specific force| from g can hide (read as a horizontal acceleration).
  double tiltSigma() const;

 private:
  double g_norm_;
  std::optional<Eigen::Quaterniond> orientation_;
  Eigen::Vector3d angular_velocity_ = Eigen::Vector3d::Zero();
  double time_ = 0.0;
  bool has_time_ = false;
  double deviation_ = 0.0;  // low-passed |a| - g (m/s^2)
};

}  // namespace vins_estimator
