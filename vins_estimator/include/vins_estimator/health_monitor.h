// The estimator's health for ROS /diagnostics, computed without ROS: one status per concern
// (input streams, initialization, tracking, solver, calibration), each OK / WARN / ERROR with
// its figures. The node feeds it from its worker thread and publishes report() once a second
// through diagnostic_updater; a fault shows while it lasts and kRecentWindow after it.
// Not thread-safe: the caller serializes the calls.
#pragma once

#include <deque>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "vins_estimator/estimator_params.h"
#include "vins_estimator/estimation_loop.h"

namespace vins_estimator {

enum class HealthLevel { kOk = 0, kWarn = 1, kError = 2 };

struct HealthStatus {
  std::string name;     // e.g. "input streams" (diagnostic_updater prefixes the node name)
  HealthLevel level = HealthLevel::kOk;
  std::string message;  // one line: what is wrong, or "ok"
  std::vector<std::pair<std::string, std::string>> values;
};

class HealthMonitor {
 public:
  // Faults are reported for this long (s of arrival time) after they happened.
  static constexpr double kRecentWindow = 5.0;
  // A stream silent this long (s) is lost.
  static constexpr double kStreamTimeout = 1.0;
  // Fewer features than this in the window: tracking is weak / lost.
  static constexpr int kWeakFeatures = 30;
  static constexpr int kLostFeatures = 10;
  // Feature frames further apart than this (s) are a gap in the image stream.
  static constexpr double kFrameGap = 0.3;
  // Calibration drift from the configured values that deserves a warning.
  static constexpr double kExtrinsicRotationDriftDeg = 3.0;
  static constexpr double kExtrinsicTranslationDrift = 0.05;  // m
  static constexpr double kTdDrift = 0.02;                     // s

  explicit HealthMonitor(const EstimatorParams& params) : params_(params) {}

  // `arrival`: the message's receipt time (s, the clock report() is called with).
  void onImu(double arrival, const InputOutcome& outcome);
  // `points`: the features the tracker sent in the frame.
  void onFrame(double arrival, const InputOutcome& outcome, size_t points);
  void onRestart(double arrival);
  // A feature frame skipped unprocessed because a newer one was already queued (the estimator
  // fell behind: the newest frame wins).
  void onStaleFrameDropped(double arrival);
  // imu_propagate carries the IMU-only attitude (no visual-inertial state yet).
  void setAttitudeOnly(bool attitude_only) { attitude_only_ = attitude_only; }
  // After each processed frame (the loop's callback).
  void onProcessedFrame(double arrival, const ProcessedFrame& frame, const Estimator& estimator);

  std::vector<HealthStatus> report(double now) const;

 private:
  struct Event {
    double time;
    std::string what;
  };
  // A kind of event: an input-stream fault (counted in the input status, at `level` while
  // recent) or another concern's.
  struct EventKind {
    std::string what;
    bool input;
    HealthLevel level;
    size_t total;
  };
  void note(double time, const std::string& what, bool input = true,
            HealthLevel level = HealthLevel::kWarn);
  // Frames that waited for the IMU stream and were taken before it started (either input).
  void noteFramesBeforeImu(double arrival, const InputOutcome& outcome);
  size_t recentCount(double now, const std::string& what) const;
  size_t totalCount(const std::string& what) const;  // since the start

  EstimatorParams params_;
  std::deque<double> imu_arrivals_, frame_arrivals_;  // the last 2 s
  std::deque<Event> events_;                          // the last kRecentWindow s
  std::vector<EventKind> kinds_;
  double last_imu_gap_ = 0.0;
  double last_clock_jump_ = 0.0;
  bool initialized_ = false;
  bool attitude_only_ = false;
  bool rest_pose_ = false;  // not initialized, publishing the pose from a start at rest
  double initialized_since_ = -std::numeric_limits<double>::infinity();
  double uninitialized_since_ = -std::numeric_limits<double>::infinity();
  size_t initializations_ = 0;
  std::string init_message_;
  int features_ = 0;
  size_t frame_points_ = 0;  // in the last feature frame
  size_t keyframes_ = 0, frames_ = 0;  // for the keyframe ratio
  double solve_ms_ = 0.0, solve_ms_max_ = 0.0;
  int iterations_ = 0;
  std::string last_solve_failure_;
  double rotation_drift_deg_ = 0.0, translation_drift_ = 0.0, td_ = 0.0;
  Eigen::Vector3d t_bc_ = Eigen::Vector3d::Zero();
};

const char* toString(HealthLevel level);

}  // namespace vins_estimator
