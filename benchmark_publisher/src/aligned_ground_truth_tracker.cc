#include "benchmark_publisher/aligned_ground_truth_tracker.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace benchmark_publisher {
namespace {

// The estimator publishes normalized quaternions; anything further off is a corrupt message.
constexpr double kQuaternionNormTolerance = 1e-3;

bool isValidPose(const Pose& pose) {
  const auto& q = pose.orientation;
  return pose.position.allFinite() && q.coeffs().allFinite() &&
         std::abs(q.norm() - 1.0) <= kQuaternionNormTolerance;
}

}  // namespace

const char* trackerStatusName(TrackerStatus status) {
  switch (status) {
    case TrackerStatus::kPublished: return "published";
    case TrackerStatus::kCollectingAlignment: return "collecting poses for the alignment";
    case TrackerStatus::kInvalidEstimate: return "invalid estimate";
    case TrackerStatus::kNoGroundTruth: return "no ground truth";
  }
  return "unknown";
}

AlignedGroundTruthTracker::AlignedGroundTruthTracker(GroundTruthTrajectory trajectory,
                                                     const Options& options)
    : trajectory_(std::move(trajectory)), options_(options) {
  if (options_.alignment_pose_count < 1) {
    throw std::invalid_argument("alignment_pose_count must be at least 1");
  }
  if (!(options_.time_tolerance > 0.0)) {
    throw std::invalid_argument("time_tolerance must be positive");
  }
}

void AlignedGroundTruthTracker::reset() {
  aligned_ = false;
  alignment_ = RigidTransform();
  alignment_pairs_.clear();
  pending_samples_.clear();
}

TrackerUpdate AlignedGroundTruthTracker::processEstimate(double stamp, const Pose& estimate) {
  TrackerUpdate update;
  if (!std::isfinite(stamp) || !isValidPose(estimate)) {
    update.status = TrackerStatus::kInvalidEstimate;
    update.message = "estimated pose has a NaN/infinite value or a non-unit quaternion; ignored";
    return update;
  }
  if (has_last_stamp_ && stamp < last_stamp_) {
    // A replayed or restarted bag: the estimator's world is new, so is the alignment.
    reset();
    update.path_reset = true;
  }
  has_last_stamp_ = true;
  last_stamp_ = stamp;

  const LookupResult lookup = trajectory_.lookup(stamp, options_.time_tolerance);
  if (lookup.status != LookupStatus::kFound) {
    std::ostringstream message;
    message.precision(3);
    message << std::fixed << "odometry stamp " << stamp << " s is "
            << lookupStatusName(lookup.status) << " (" << trajectory_.startTime() << " .. "
            << trajectory_.endTime() << " s, nearest sample " << lookup.nearest_sample_distance
            << " s away, tolerance " << options_.time_tolerance << " s); ignored";
    update.status = TrackerStatus::kNoGroundTruth;
    update.message = message.str();
    return update;
  }

  if (!aligned_) {
    alignment_pairs_.push_back({Pose{lookup.sample.position, lookup.sample.orientation}, estimate});
    pending_samples_.push_back(lookup.sample);
    if (static_cast<int>(alignment_pairs_.size()) < options_.alignment_pose_count) {
      update.status = TrackerStatus::kCollectingAlignment;
      update.message = "collected " + std::to_string(alignment_pairs_.size()) + " of " +
                       std::to_string(options_.alignment_pose_count) + " poses for the alignment";
      return update;
    }
    try {
      alignment_ = estimateAlignment(alignment_pairs_, options_.alignment_mode);
    } catch (const std::invalid_argument& error) {
      // Cannot happen for real poses (yaw is undetermined only for 90 deg tilts); start over.
      reset();
      update.status = TrackerStatus::kCollectingAlignment;
      update.message = std::string("alignment failed, collecting again: ") + error.what();
      return update;
    }
    aligned_ = true;
    // The poses that went into the alignment are published now, so the path starts with them.
    for (std::size_t i = 0; i + 1 < pending_samples_.size(); ++i) {
      update.new_path_samples.push_back(alignment_.apply(pending_samples_[i]));
    }
    pending_samples_.clear();
    alignment_pairs_.clear();
  }
  update.status = TrackerStatus::kPublished;
  update.odometry = alignment_.apply(lookup.sample);
  update.new_path_samples.push_back(update.odometry);
  return update;
}

}  // namespace benchmark_publisher
