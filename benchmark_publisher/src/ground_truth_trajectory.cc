#include "benchmark_publisher/ground_truth_trajectory.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace benchmark_publisher {

const char* lookupStatusName(LookupStatus status) {
  switch (status) {
    case LookupStatus::kFound: return "found";
    case LookupStatus::kBeforeStart: return "before the start of the ground truth";
    case LookupStatus::kAfterEnd: return "after the end of the ground truth";
    case LookupStatus::kInGap: return "in a gap of the ground truth";
  }
  return "unknown";
}

GroundTruthTrajectory::GroundTruthTrajectory(std::vector<GroundTruthSample> samples,
                                             bool has_velocity)
    : samples_(std::move(samples)) {
  if (samples_.empty()) throw std::invalid_argument("ground-truth trajectory has no samples");
  for (std::size_t i = 0; i < samples_.size(); ++i) {
    if (!std::isfinite(samples_[i].time) ||
        (i > 0 && samples_[i].time <= samples_[i - 1].time)) {
      throw std::invalid_argument("ground-truth sample " + std::to_string(i) +
                                  ": times must be finite and strictly increasing");
    }
  }
  if (!has_velocity) differentiateVelocities();
}

void GroundTruthTrajectory::differentiateVelocities() {
  const std::size_t count = samples_.size();
  if (count < 2) return;  // a single sample: velocity stays zero
  for (std::size_t i = 0; i < count; ++i) {
    // Central differences inside, one-sided at the ends.
    const std::size_t before = i == 0 ? 0 : i - 1;
    const std::size_t after = i + 1 == count ? i : i + 1;
    samples_[i].velocity = (samples_[after].position - samples_[before].position) /
                           (samples_[after].time - samples_[before].time);
  }
}

LookupResult GroundTruthTrajectory::lookup(double time, double tolerance) const {
  LookupResult result;
  if (!std::isfinite(time)) {
    result.status = LookupStatus::kInGap;
    result.nearest_sample_distance = std::numeric_limits<double>::infinity();
    return result;
  }
  // First sample strictly after `time`; its predecessor is at or before it.
  const auto after = std::upper_bound(
      samples_.begin(), samples_.end(), time,
      [](double t, const GroundTruthSample& sample) { return t < sample.time; });
  if (after == samples_.begin()) {
    result.nearest_sample_distance = samples_.front().time - time;
    result.status = result.nearest_sample_distance <= tolerance ? LookupStatus::kFound
                                                                 : LookupStatus::kBeforeStart;
    result.sample = samples_.front();
    result.sample.time = time;
    return result;
  }
  if (after == samples_.end()) {
    result.nearest_sample_distance = time - samples_.back().time;
    result.status = result.nearest_sample_distance <= tolerance ? LookupStatus::kFound
                                                                 : LookupStatus::kAfterEnd;
    result.sample = samples_.back();
    result.sample.time = time;
    return result;
  }
  const GroundTruthSample& first = *(after - 1);
  const GroundTruthSample& second = *after;
  result.nearest_sample_distance = std::min(time - first.time, second.time - time);
  if (result.nearest_sample_distance > tolerance) {
    result.status = LookupStatus::kInGap;
    return result;
  }
  const double fraction = (time - first.time) / (second.time - first.time);
  result.status = LookupStatus::kFound;
  result.sample.time = time;
  result.sample.position = first.position + fraction * (second.position - first.position);
  result.sample.velocity = first.velocity + fraction * (second.velocity - first.velocity);
  result.sample.orientation = first.orientation.slerp(fraction, second.orientation).normalized();
  return result;
}

}  // namespace benchmark_publisher
