// Standstill: is the platform at rest, and what does the IMU say while it is?
//
// At rest the state is known without vision (static initialization): velocity zero, roll and
// pitch from the mean specific force, gyro bias from the mean rate. Rest is decided per frame
// from two independent cues, since neither is enough alone:
//   - the image: the tracked features have not moved (median pixel displacement since the rest
//     began), which is blind to nothing but a textureless view;
//   - the IMU: the mean specific force and rate of each frame interval equal those of the whole
//     rest span. Means, not variances: a multicopter idling on the ground vibrates far above
//     the sensor noise (EuRoC V1_01: 0.2-1.4 m/s^2 RMS at rest), and the vibration averages out.
#pragma once

#include <algorithm>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "vins_estimator/measurements.h"

namespace vins_estimator {

struct StandstillOptions {
  // Median displacement of the features tracked since the rest began (px). 1 px is ~0.1 deg of
  // rotation at a 460 px focal length, or 1 cm of translation at 5 m.
  double max_feature_motion_px = 1.0;
  int min_tracked_features = 20;  // fewer in common with the rest's first frame: no visual cue
  // A frame interval's mean specific force / rate against the rest span's mean.
  double max_accel_change = 0.5;   // m/s^2
  double max_gyro_change = 0.03;   // rad/s
  // A span is rest only once it lasts this long (s): a slowly moving platform can pass the tests
  // above for one frame interval, not for several.
  double min_duration = 0.3;
  void validate() const;
};

class StandstillDetector {
 public:
  explicit StandstillDetector(const StandstillOptions& options = StandstillOptions());

  // The frame at `timestamp` (IMU clock) with the IMU samples since the previous frame.
  void addFrame(double timestamp, const std::vector<ImuSample>& imu,
                const std::vector<FeaturePoint>& points);
  void reset();

  // The newest frame belongs to an unbroken rest span of at least min_duration.
  bool atRest() const { return at_rest_; }
  // Since the first frame of the current rest span (0 when not at rest).
  double restDuration() const { return at_rest_ ? newest_time_ - rest_start_time_ : 0.0; }
  // The first frame of the current rest span (it is at rest too once a later frame confirms).
  double restStartTime() const { return rest_start_time_; }
  int restSampleCount() const { return sample_count_; }
  // Means over the IMU samples of the rest span (valid when restSampleCount() > 0).
  Eigen::Vector3d meanAccel() const { return accel_sum_ / std::max(sample_count_, 1); }
  Eigen::Vector3d meanGyro() const { return gyro_sum_ / std::max(sample_count_, 1); }
  // Why the newest frame is not at rest (empty when it is), for the log.
  const std::string& reason() const { return reason_; }

 private:
  void startSpan(double timestamp, const std::vector<FeaturePoint>& points);

  StandstillOptions options_;
  bool at_rest_ = false;
  bool has_frame_ = false;
  double rest_start_time_ = 0.0;
  double newest_time_ = 0.0;
  std::unordered_map<int, Eigen::Vector2d> reference_pixels_;  // at the span's first frame
  Eigen::Vector3d accel_sum_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_sum_ = Eigen::Vector3d::Zero();
  int sample_count_ = 0;
  std::string reason_;
};

}  // namespace vins_estimator
