// IMU-rate state output (paper VI-F): the latest optimized state is propagated with every newer
// IMU sample by mid-point integration, using the state's biases and the world gravity. When a
// new optimized state arrives the propagation restarts from it and re-integrates the buffered
// samples newer than it, so the output never drifts further than one frame interval of IMU.
// With the IMU noise given, the state's covariance is propagated along (first-order error
// dynamics, the noise of each sample added), so the output's uncertainty grows between states.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <deque>
#include <optional>

#include "vins_estimator/estimator_outputs.h"
#include "vins_estimator/imu_noise.h"
#include "vins_estimator/measurements.h"
#include "vins_estimator/state_layout.h"

namespace vins_estimator {

class ImuPropagator {
 public:
  // A step longer than this (s) is not integrated: the propagated state is dropped until the
  // next rebase (the estimator resets on such gaps too).
  static constexpr double kDefaultMaxStep = 0.5;
  // Samples kept while there is no state to propagate (s): enough for any frame latency.
  static constexpr double kDefaultHistory = 2.0;

  // `gravity_world` is g^w in the estimator's convention: (0, 0, g_norm), i.e. the accelerometer
  // reads R^T (a + g^w) + ba.
  // Error-state order of the estimator's StateCovariance: [dp, dtheta (body, right), dv, dba,
  // dbg], position and velocity in the world frame.
  using Covariance = Eigen::Matrix<double, kImuStateSize, kImuStateSize>;

  explicit ImuPropagator(const Eigen::Vector3d& gravity_world, double max_step = kDefaultMaxStep,
                         double history = kDefaultHistory,
                         const std::optional<ImuNoise>& noise = std::nullopt);

  // Adds a sample (IMU clock). Non-finite samples and samples not newer than the last one are
  // ignored (returns false). Returns true when the propagated state advanced to sample.t.
  bool addImu(const ImuSample& sample);

  // Restarts the propagation from `state` (at state.timestamp) and re-integrates the buffered
  // samples newer than it. A state older than the previous base is ignored (returns false).
  // `covariance` (optional): the state's, propagated from there when the noise is known.
  bool rebase(const BodyState& state, const std::optional<Covariance>& covariance = std::nullopt);

  // Forgets the state and the buffered samples (after an estimator reset).
  void reset();

  bool hasState() const { return has_state_; }
  // The propagated state at the newest integrated sample (valid when hasState()).
  const BodyState& state() const { return state_; }
  // Bias-corrected angular rate of the newest integrated sample (body frame, rad/s).
  const Eigen::Vector3d& angularVelocity() const { return angular_velocity_; }
  size_t bufferedSamples() const { return samples_.size(); }
  // The propagated state's covariance (none without a rebase covariance or without the noise).
  const std::optional<Covariance>& covariance() const { return covariance_; }

 private:
  // One mid-point step from the measurement `from` (at state_.timestamp) to `to`; false (and
  // the state dropped) when the step exceeds max_step_.
  bool integrate(const ImuSample& from, const ImuSample& to);
  // One step of covariance_ with the bias-corrected specific force and rate, before the state
  // moves.
  void propagateCovariance(const Eigen::Vector3d& acc_body, const Eigen::Vector3d& rate,
                           double dt);
  void trimSamples();

  Eigen::Vector3d gravity_world_;
  double max_step_;
  double history_;
  std::deque<ImuSample> samples_;  // time-ordered; from the last one at/before the base time
  bool has_base_ = false;
  double base_time_ = 0.0;         // time of the last accepted rebase state
  bool has_state_ = false;
  BodyState state_;
  Eigen::Quaterniond orientation_ = Eigen::Quaterniond::Identity();  // state_.R, integrated
  std::optional<ImuSample> last_integrated_;  // the measurement at state_.timestamp
  Eigen::Vector3d angular_velocity_ = Eigen::Vector3d::Zero();
  std::optional<ImuNoise> noise_;
  std::optional<Covariance> covariance_;
};

}  // namespace vins_estimator
