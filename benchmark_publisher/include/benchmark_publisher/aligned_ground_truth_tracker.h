// Follows the estimator's odometry: for each estimated pose, the ground truth at its stamp
// expressed in the estimator's world frame, once the alignment is known.
#pragma once

#include <string>
#include <vector>

#include "benchmark_publisher/frame_alignment.h"
#include "benchmark_publisher/ground_truth_trajectory.h"

namespace benchmark_publisher {

enum class TrackerStatus {
  kPublished,             // `odometry` and `new_path_samples` hold aligned ground truth
  kCollectingAlignment,   // matched, but still gathering poses for the alignment
  kInvalidEstimate,       // NaN or non-unit quaternion in the estimate: ignored
  kNoGroundTruth,         // stamp outside the ground truth (or in a gap): ignored
};

const char* trackerStatusName(TrackerStatus status);

struct TrackerUpdate {
  TrackerStatus status = TrackerStatus::kNoGroundTruth;
  // The path restarted (time went backwards: a replayed bag): drop the published path.
  bool path_reset = false;
  GroundTruthSample odometry;                     // valid when kPublished
  std::vector<GroundTruthSample> new_path_samples;  // to append to the path, in time order
  std::string message;                            // why, for the log, when not published
};

class AlignedGroundTruthTracker {
 public:
  struct Options {
    AlignmentMode alignment_mode = AlignmentMode::kYawAndTranslation;
    int alignment_pose_count = 10;
    double time_tolerance = 0.05;  // s
  };

  AlignedGroundTruthTracker(GroundTruthTrajectory trajectory, const Options& options);

  TrackerUpdate processEstimate(double stamp, const Pose& estimate);

  bool isAligned() const { return aligned_; }
  const RigidTransform& alignment() const { return alignment_; }

 private:
  void reset();

  GroundTruthTrajectory trajectory_;
  Options options_;
  bool aligned_ = false;
  RigidTransform alignment_;
  std::vector<PosePair> alignment_pairs_;
  std::vector<GroundTruthSample> pending_samples_;  // ground truth at the alignment stamps
  bool has_last_stamp_ = false;
  double last_stamp_ = 0.0;
};

}  // namespace benchmark_publisher
