// Buffers IMU samples and feature frames as they arrive and hands out each frame together with
// the IMU samples between the previous frame and it. Guards the estimator against bad input:
// every add reports what was done with the measurement so the caller (the node) can log it.
#pragma once

#include <deque>
#include <optional>
#include <string>

#include "vins_estimator/measurements.h"

namespace vins_estimator {

enum class InputStatus {
  kAccepted,
  kDroppedNonFinite,      // NaN/inf in a value: dropped; the stream is also flagged for reset
  kDroppedDuplicate,      // same timestamp as the previous sample
  kDroppedOutOfOrder,     // older than the previous sample
  kAcceptedAfterGap,      // accepted, but the gap to the previous sample exceeded the limit:
                          // the estimator must reset (the IMU cannot bridge it)
  kDroppedBeforeImu,      // a feature frame older than the first IMU sample
};

const char* toString(InputStatus status);

class MeasurementBuffer {
 public:
  // An IMU gap larger than this (s) cannot be integrated reliably.
  static constexpr double kDefaultMaxImuGap = 0.5;

  explicit MeasurementBuffer(double max_imu_gap = kDefaultMaxImuGap) : max_imu_gap_(max_imu_gap) {}

  InputStatus addImu(const ImuSample& sample);
  InputStatus addFrame(const FeatureFrame& frame);

  // The oldest frame whose IMU coverage is complete (an IMU sample at or after its time + td
  // has arrived), with the IMU samples from the previous popped frame's time (or the first IMU
  // sample) to the frame's time + td, interpolated at both ends. Empty when not yet available.
  std::optional<SynchronizedMeasurement> pop(double td);

  // Forgets everything (after a reset of the estimator).
  void clear();

  size_t pendingFrames() const { return frames_.size(); }
  size_t pendingImu() const { return imu_.size(); }

 private:
  double max_imu_gap_;
  std::deque<ImuSample> imu_;
  std::deque<FeatureFrame> frames_;
  std::optional<double> last_imu_time_;
  std::optional<double> last_frame_time_;
  std::optional<ImuSample> carry_;  // the interpolated sample at the last popped frame's time
};

// Linear interpolation of two IMU samples at time t (a.t <= t <= b.t).
ImuSample interpolate(const ImuSample& a, const ImuSample& b, double t);

}  // namespace vins_estimator
