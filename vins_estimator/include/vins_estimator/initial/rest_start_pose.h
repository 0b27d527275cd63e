// The pose published between a start at rest and the first visual-inertial initialization.
//
// At rest the pose is known without vision: position and yaw define the world frame (origin and
// yaw zero), roll and pitch come from the mean specific force, the velocity is zero and the gyro
// bias is the mean rate. Once the platform moves, this state is dead-reckoned with the IMU until
// vision initializes; the estimator then places the initialized window in this pose's frame (its
// continuity anchor), so the output continues instead of starting again at a new origin.
// Unlike static_initialization the window itself still waits for the visual-inertial alignment:
// only the output starts at rest.
#pragma once

#include <deque>
#include <optional>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "vins_estimator/body_state.h"
#include "vins_estimator/imu_noise.h"
#include "vins_estimator/imu_propagator.h"
#include "vins_estimator/initial/standstill.h"
#include "vins_estimator/measurements.h"

namespace vins_estimator {

struct RestStartPoseOptions {
  // The pose is published once the standstill detector has seen this long a rest (s).
  double min_rest_duration = 0.3;
  // The tilt is taken from the mean specific force over the rest's last tilt_window seconds: a
  // platform on the ground settles by a fraction of a degree as its rotors spin up (EuRoC V2_01:
  // 0.4 deg over its 2.5 s of rest), too slowly for the rest detection, and the motion starts from
  // the newest tilt, not the mean one (0.3 deg off is 0.05 m/s^2, 2.5 cm after 1 s).
  double tilt_window = 0.5;
  // Dead-reckoned poses are given for this long (s) after the rest ends (the estimator publishes
  // them only when it has no window started at rest, which tracks the motion better); later the
  // output falls back to attitude only until vision initializes (0.5-2 s after the rest ends on
  // the EuRoC trajectories). On those the dead reckoning is off by 1-2 cm after 1 s: what is
  // left of the tilt and the gyro bias (a platform settling on the ground turns too slowly for
  // the rest detection, and that rate ends up in the gyro bias), growing with t^2 to t^3.
  double max_dead_reckoning = 1.0;
  // The dead reckoning goes on for this long (s) to place the initialization (weighted by its
  // growing uncertainty, so the frames nearest the rest count most); then the position is held.
  double max_prediction = 5.0;
  // The accelerometer bias is not separable from the tilt at rest: with this prior standard
  // deviation (m/s^2) on it, the tilt is known to accel_bias_sigma / g rad.
  double accel_bias_sigma = 0.1;
  // Velocity at rest (m/s): what the standstill detector lets through (1 px of feature motion
  // over its 0.3 s at a few metres).
  double velocity_sigma = 0.01;
  // Position and yaw are the world frame's definition at rest: known up to this (m, rad), kept
  // non-zero so the covariance stays invertible for a consumer.
  double position_sigma = 1e-3;
  double yaw_sigma = 1e-3;
  void validate() const;
};

class RestStartPose {
 public:
  using Covariance = ImuPropagator::Covariance;
  // The state predicted for one frame, with the variance of its position (m^2 per axis;
  // infinite once the position is only held; the attitude still follows the gyro then).
  struct Prediction {
    double timestamp = 0.0;
    BodyState state;
    double position_variance = 0.0;
  };

  RestStartPose(const Eigen::Vector3d& gravity_world, const ImuNoise& noise,
                const RestStartPoseOptions& options = RestStartPoseOptions());

  // One frame at `timestamp` (IMU clock) with the IMU samples since the previous frame, after
  // `standstill` has seen it. A timestamp older than the newest frame starts over (a new stream);
  // bridged samples (an IMU gap) end the dead reckoning: the position is held and nothing is
  // published until the next rest.
  void addFrame(double timestamp, const std::vector<ImuSample>& imu,
                const StandstillDetector& standstill);
  void reset();

  // A rest was seen since the last reset.
  bool started() const { return started_; }
  // The newest frame at rest (valid when started()).
  double restEnd() const { return rest_end_; }
  // The state to publish for the newest frame and its covariance: unset before a rest, and once
  // the rest ended more than max_dead_reckoning ago (or an IMU gap broke the dead reckoning).
  const std::optional<BodyState>& pose() const { return pose_; }
  const std::optional<Covariance>& covariance() const { return covariance_; }
  // The state predicted for each recent frame, for placing the initialized window in this frame.
  // At most kPredictions.
  const std::deque<Prediction>& predictions() const { return predictions_; }
  // The prediction for the frame at `timestamp` (within 1 us), if one was made.
  const Prediction* predictionAt(double timestamp) const;

  static constexpr size_t kPredictions = 64;

 private:
  struct SpecificForce {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    int samples = 0;
  };
  // Mean specific force of the buffered samples in [from, to].
  SpecificForce recentSpecificForce(double from, double to) const;
  BodyState stateAtRest(double timestamp, const SpecificForce& force,
                        const StandstillDetector& standstill) const;
  Covariance covarianceAtRest(const SpecificForce& force,
                              const StandstillDetector& standstill) const;

  Eigen::Vector3d gravity_world_;
  ImuNoise noise_;
  RestStartPoseOptions options_;
  ImuPropagator propagator_;
  std::deque<ImuSample> recent_;  // the last tilt_window seconds of samples, and a margin
  std::optional<double> previous_frame_time_;
  bool started_ = false;
  bool reckoning_ = false;  // the dead reckoning since the rest is still going
  double rest_end_ = 0.0;  // the newest frame at rest
  BodyState last_;         // the newest frame's predicted state
  std::optional<BodyState> pose_;
  std::optional<Covariance> covariance_;
  std::deque<Prediction> predictions_;
};

}  // namespace vins_estimator
