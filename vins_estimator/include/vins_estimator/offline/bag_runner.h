// Offline mode: reads a bag (rosbag C++ API, no roscore) and runs the whole front end and
// estimator in one process, in bag order, as fast as possible: images through FeatureTracker
// (same parameters and publishing-rate logic as the feature_tracker node), the published feature
// frames through the same message conversion as the vins_estimator node, and everything through
// the node's EstimationLoop. Writes the same vins_result_no_loop.csv. Deterministic: the tracker
// (with the bag reading) and the estimator run on two threads joined by a FIFO, so the estimator
// sees exactly the inputs and order of a single-threaded run, and there is no wall-clock solver
// budget (see BagRunOptions).
#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>

#include <cv_bridge/cv_bridge.h>
#include <feature_tracker/feature_tracker.h>
#include <opencv2/core.hpp>
#include <rosbag/view.h>

#include "vins_estimator/offline/run_statistics.h"
#include "vins_estimator/estimator_params.h"
#include "vins_estimator/estimation_loop.h"
#include "vins_estimator/relocalization.h"

namespace vins_estimator {
namespace offline {

// A keyframe the estimator made final (what the node publishes as keyframe_pose / keyframe_point)
// with the grey image of its stamp, for the pose graph.
struct KeyframeWithImage {
  int64_t stamp_ns = 0;      // image stamp (camera clock): the node's keyframe message stamp
  KeyframeOutput keyframe;   // body state (IMU clock) and the keyframe's points
  cv::Mat image;             // CV_8UC1; valid during the callback only (clone to keep it)
  Eigen::Matrix3d R_bc = Eigen::Matrix3d::Identity();  // the estimator's current extrinsic
  Eigen::Vector3d t_bc = Eigen::Vector3d::Zero();
};
// May answer with a relocalization request (a loop found for this keyframe) for the next solve.
using KeyframeCallback =
    std::function<std::optional<RelocalizationRequest>(const KeyframeWithImage&)>;
using RelocalizationCallback = std::function<void(const RelocalizationResult&)>;

struct BagRunOptions {
  std::string config_file;
  std::string bag_path;
  std::string output_dir;    // empty: the config's output_path
  std::string vins_folder;   // holds config/fisheye_mask.jpg; empty: chooseVinsFolder's (logged)
  // The node bounds each solve by max_solver_time of wall time; offline that would make results
  // depend on the machine's load, so by default only the iteration budget applies.
  bool wall_clock_solver_budget = false;
  // Tracker and estimator on two threads (same results, ~1.5x less wall time on two cores).
  bool pipelined = true;
  double progress_interval = 10.0;  // bag seconds between progress lines; <= 0: none
  // When set: a CSV of every initialization attempt (bag time, refused / accepted, the reason)
  // and, for each accepted one, the window's states (for scoring scale and gravity against
  // ground truth: support_files/scripts/score_initialization.py).
  std::string initialization_log;
  // When set: a CSV with one line per initialized frame, its image stamp and the marginal
  // covariance of its state (covariance_io.h), for consistency checks against ground truth
  // (support_files/scripts/measure_covariance_consistency.py).
  std::string covariance_log;
  std::FILE* log = stderr;          // progress and warnings
  // Called on the estimator thread, in bag order, for every new keyframe (empty: images are not
  // kept and the run is exactly the plain VIO run). Exceptions end the run.
  KeyframeCallback on_keyframe;
  // Called on the estimator thread after each solve that used a relocalization request.
  RelocalizationCallback on_relocalization;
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
  // One input of the estimator, in bag order (made by the reading/tracking thread).
  struct EstimatorInput {
    enum class Kind { kImu, kFrame, kRestart };
    Kind kind = Kind::kImu;
    double bag_time = 0.0;  // s since the bag's start
    ImuSample imu;
    FeatureFrame frame;
    int64_t stamp_ns = 0;
    // The grey image of a frame, only with on_keyframe. Keeps the bag message alive, since
    // toCvShare's Mat may point into it.
    cv_bridge::CvImageConstPtr image;
  };

  // Throws std::runtime_error naming every (config key, topic) of `key_topics` without messages
  // in the bag, with the bag's topics, types and message counts.
  void requireTopics(const rosbag::Bag& bag,
                     const std::vector<std::pair<std::string, std::string>>& key_topics) const;
  // Reads the bag, tracks the images and hands every estimator input to `emit` in bag order.
  void readAndTrack(rosbag::View& view, const std::function<bool(EstimatorInput&&)>& emit,
                    std::vector<double>* tracker_ms);
  // Estimator side: feeds one input to the EstimationLoop (and prints progress).
  void feedEstimator(const EstimatorInput& input);
  // Frames that waited for the IMU stream and were taken before it started: counted and logged.
  void reportFramesBeforeImu(const InputOutcome& outcome, double bag_time);
  void onFrame(const ProcessedFrame& frame, const Estimator& estimator);
  void logInitialization(const ProcessedFrame& frame, const Estimator& estimator);
  // Finds the keyframe's image among the recent ones and calls options_.on_keyframe.
  void handOutKeyframe(const KeyframeOutput& keyframe, const Estimator& estimator);
  // Thread-safe: both threads warn.
  void warn(const std::string& kind, const std::string& message);

  BagRunOptions options_;
  EstimatorParams estimator_params_;
  feature_tracker::TrackerParams tracker_params_;
  std::unique_ptr<feature_tracker::FeatureTracker> tracker_;
  std::unique_ptr<EstimationLoop> loop_;
  std::mutex warnings_mutex_;
  std::map<std::string, size_t> warnings_;  // per kind: only the first few are printed
  // Written by the reading thread: images, images_skipped, images_not_tracked, feature_frames,
  // imu_samples; by the estimator thread: input_problems, initializations, initialized_at,
  // first_pose_at; the rest after both end.
  RunSummary summary_;
  double next_progress_ = 0.0;  // estimator thread
  std::chrono::steady_clock::time_point wall_start_;
  std::vector<double> estimator_ms_;
  std::vector<double> solve_ms_, solver_iterations_;  // tracking frames only
  double bag_start_ = 0.0;
  // Estimator thread, with on_keyframe: the images of the last frames fed (the keyframe is the
  // frame two before the newest processed one; frames may wait for IMU data before processing).
  std::deque<std::pair<int64_t, cv_bridge::CvImageConstPtr>> recent_images_;
  using LogFile = std::unique_ptr<std::FILE, int (*)(std::FILE*)>;
  // Opens `path` for writing with its `header` line; throws naming the log and the path.
  static void openLog(const std::string& path, const std::string& what,
                      const std::string& header, LogFile* log);
  LogFile initialization_log_{nullptr, &std::fclose};
  LogFile covariance_log_{nullptr, &std::fclose};
};

}  // namespace offline
}  // namespace vins_estimator
