// Offline mode: reads a bag (rosbag C++ API, no roscore) and runs the whole front end and
// estimator in one process, in bag order, as fast as possible: images through FeatureTracker
// (same parameters and publishing-rate logic as the feature_tracker node), the published feature
// frames through the same message conversion as the vins_estimator node, and everything through
// the node's EstimationLoop. Writes the same vins_result_no_loop.csv. Deterministic: no threads
// with a run-dependent order, and no wall-clock solver budget (see BagRunOptions).
#pragma once

#include <cstdio>
#include <map>
#include <memory>
#include <string>

#include <feature_tracker/feature_tracker.h>

#include "offline/run_statistics.h"
#include "vins_estimator/estimator_params.h"
#include "vins_estimator/output/estimation_loop.h"

namespace vins_estimator {
namespace offline {

struct BagRunOptions {
  std::string config_file;
  std::string bag_path;
  std::string output_dir;    // empty: the config's output_path
  std::string vins_folder;   // holds config/fisheye_mask.jpg; empty: the config folder's parent's parent
  // The node bounds each solve by max_solver_time of wall time; offline that would make results
  // depend on the machine's load, so by default only the iteration budget applies.
  bool wall_clock_solver_budget = false;
  double progress_interval = 10.0;  // bag seconds between progress lines; <= 0: none
  std::FILE* log = stderr;          // progress and warnings
};

class BagRunner {
 public:
  // Loads the estimator and tracker parameters and opens the output files. Throws
  // camera_model::ConfigError for a bad config, std::runtime_error for unwritable output.
  explicit BagRunner(const BagRunOptions& options);
  ~BagRunner();

  // Plays the whole bag. Throws std::runtime_error when the bag cannot be read or holds none of
  // the configured image / IMU topics.
  RunSummary run();

  const EstimatorParams& estimatorParams() const { return estimator_params_; }

 private:
  void onFrame(const ProcessedFrame& frame);
  void warn(const std::string& kind, const std::string& message);

  BagRunOptions options_;
  EstimatorParams estimator_params_;
  feature_tracker::TrackerParams tracker_params_;
  std::unique_ptr<feature_tracker::FeatureTracker> tracker_;
  std::unique_ptr<EstimationLoop> loop_;
  std::map<std::string, size_t> warnings_;  // per kind: only the first few are printed
  RunSummary summary_;
  std::vector<double> estimator_ms_;
  double bag_start_ = 0.0;
};

}  // namespace offline
}  // namespace vins_estimator
