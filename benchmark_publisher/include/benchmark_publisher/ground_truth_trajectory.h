// Time lookup in a ground-truth trajectory: nearest sample within a tolerance, interpolated.
#pragma once

#include <vector>

#include "benchmark_publisher/ground_truth_sample.h"

namespace benchmark_publisher {

enum class LookupStatus {
  kFound,
  kBeforeStart,  // more than the tolerance before the first sample
  kAfterEnd,     // more than the tolerance after the last sample
  kInGap,        // inside the time range, but no sample within the tolerance (data gap)
};

const char* lookupStatusName(LookupStatus status);

struct LookupResult {
  LookupStatus status = LookupStatus::kBeforeStart;
  GroundTruthSample sample;             // valid when status == kFound
  double nearest_sample_distance = 0.0;  // s, |t - time of the nearest sample|
};

class GroundTruthTrajectory {
 public:
  // `samples` must be non-empty with strictly increasing, finite times (as the loader returns
  // them); `has_velocity` says whether their velocity is measured or must be differentiated.
  // Throws std::invalid_argument otherwise.
  GroundTruthTrajectory(std::vector<GroundTruthSample> samples, bool has_velocity);

  // The state at `time`: interpolated between the bracketing samples (linear position and
  // velocity, slerp orientation) when the nearest sample is within `tolerance`; at the ends of
  // the range, the end sample itself.
  LookupResult lookup(double time, double tolerance) const;

  double startTime() const { return samples_.front().time; }
  double endTime() const { return samples_.back().time; }
  const std::vector<GroundTruthSample>& samples() const { return samples_; }

 private:
  // Velocity by finite differences between neighbours, for files without measured velocity.
  void differentiateVelocities();

  std::vector<GroundTruthSample> samples_;
};

}  // namespace benchmark_publisher
