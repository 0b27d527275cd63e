// Summary figures of an offline run: per-frame timing percentiles and the run's totals.
#pragma once

#include <cstdio>
#include <optional>
#include <string>
#include <vector>

namespace vins_estimator {
namespace offline {

struct TimingStats {
  size_t count = 0;
  double mean_ms = 0.0, median_ms = 0.0, p95_ms = 0.0, max_ms = 0.0;
};

// Linear interpolation between the closest ranks; `fraction` in [0, 1]. 0 for no samples.
double percentile(std::vector<double> samples, double fraction);
TimingStats summarizeTimes(const std::vector<double>& samples_ms);

struct RunSummary {
  size_t images = 0;               // image messages read
  size_t images_skipped = 0;       // refused by the tracker or not convertible
  size_t feature_frames = 0;       // frames the tracker published
  size_t images_not_tracked = 0;   // unpublished images the tracker skipped (slow motion)
  size_t frames_processed = 0;     // frames the estimator processed
  size_t poses_written = 0;        // lines of vins_result_no_loop.csv
  size_t imu_samples = 0;
  size_t input_problems = 0;       // IMU / frames dropped by the measurement buffer
  std::optional<double> initialized_at;  // s after the first message of the bag
  std::optional<double> first_pose_at;   // the first pose written (a start at rest: before that)
  size_t initializations = 0;      // successful initializations (1 + re-initializations)
  size_t initialization_refusals = 0;  // attempts the initializer refused (too little motion...)
  size_t failure_resets = 0;       // the estimator's failure detection
  size_t input_resets = 0;         // IMU gaps, non-finite IMU, tracker restarts
  size_t solve_failures = 0;       // window solves whose solver failed (FrameReport::solve.failure)
  double final_td = 0.0;           // s, the estimator's camera-IMU time offset at the end
  double bag_duration_s = 0.0;
  double wall_s = 0.0;
  double cpu_s = 0.0;              // user + system time of the process during the run
  TimingStats tracker;             // FeatureTracker::processImage per image
  TimingStats estimator;           // Estimator::process per frame
  TimingStats window_solve;        // the window solve (either window_solver), per tracking frame
  TimingStats solver_iterations;   // iterations of that solve (counts, not ms)

  double realTimeFactor() const { return wall_s > 0.0 ? bag_duration_s / wall_s : 0.0; }
  // Why the run produced nothing (no frame reached the estimator), empty when it did: for the
  // runners' exit status, since an empty result is no success.
  std::string nothingProcessedReason() const;
};

void printSummary(const RunSummary& summary, std::FILE* out);

}  // namespace offline
}  // namespace vins_estimator
