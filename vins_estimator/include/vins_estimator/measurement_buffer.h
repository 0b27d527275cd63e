// Buffers IMU samples and feature frames as they arrive and hands out each frame together with
// the IMU samples between the previous frame and it. Guards the estimator against bad input:
// every add reports what was done with the measurement so the caller (the node) can log it.
//
// IMU faults are absorbed here where they can be: a non-finite, out-of-range or spiking sample is
// dropped, and the hole it leaves, like any gap of up to ImuInputLimits::max_bridged_gap, is
// bridged: the samples on both sides are interpolated and the interval is flagged
// (ImuSample::bridged_gap) so the preintegration widens its covariance by the measured
// interpolation error (bridgedGapError). Spikes are judged against the two samples on either
// side, so samples leave the buffer two samples after they arrive (10 ms at 200 Hz).
#pragma once

#include <array>
#include <deque>
#include <optional>
#include <string>

#include "vins_estimator/measurements.h"

namespace vins_estimator {

enum class InputStatus {
  kAccepted,
  kAcceptedBridged,       // accepted after a gap short enough to bridge (interpolated)
  kAcceptedAfterGap,      // accepted, but after a gap too long to bridge: the estimator must
                          // reset (this sample starts the new IMU stream)
  kAcceptedNewStream,     // older than the stream by more than kNewStreamJump: a new stream
                          // (a replayed bag, a restarted driver); the estimator must reset
  kDroppedNonFinite,      // NaN/inf in a value: dropped (an IMU sample's hole is bridged)
  kDroppedOutOfRange,     // an IMU value beyond the sensor's range: dropped and bridged
  kDroppedSpike,          // an IMU sample inconsistent with its neighbours: dropped and bridged
  kDroppedDuplicate,      // same timestamp as the previous sample
  kDroppedOutOfOrder,     // older than the previous sample
  kDroppedBeforeImu,      // a feature frame before any IMU sample while an earlier one waits
};

const char* toString(InputStatus status);

// What the IMU stream may do before its samples are refused (config keys in estimator_params.h).
struct ImuInputLimits {
  double acc_range = 160.0;       // m/s^2 per axis (16 g: MEMS accelerometers' common maximum)
  double gyr_range = 35.0;        // rad/s per axis (2000 deg/s)
  // Longer gaps reset the estimator. Up to it the images carry the motion through the gap while
  // the bridged interval's covariance grows with the interpolation error (bridgedGapError: 0.024 m
  // and 0.04 rad at 0.2 s, 1 m and 0.2 rad at 1 s, no information left beyond 5 s); a longer
  // loss of the IMU is treated as the end of the stream.
  double max_bridged_gap = 30.0;  // s
};

// True when every axis of `sample` lies within the sensor's range.
bool withinRange(const ImuSample& sample, const ImuInputLimits& limits);

class MeasurementBuffer {
 public:
  // A sample deviating from the median of itself and its (up to) four neighbours by more than
  // this is a spike. The real EuRoC V1_01 stream (a flying MAV) deviates at most 11.5 m/s^2 and
  // 0.3 rad/s from its neighbours' mean.
  static constexpr double kSpikeAcc = 30.0;  // m/s^2
  static constexpr double kSpikeGyr = 5.0;   // rad/s
  // A step longer than this many nominal sample periods is a gap to bridge.
  static constexpr double kGapPeriods = 2.5;
  // A message this much older than its stream (s) starts a new stream; less is out of order.
  static constexpr double kNewStreamJump = 1.0;

  explicit MeasurementBuffer(const ImuInputLimits& limits = ImuInputLimits()) : limits_(limits) {}

  // Status of `sample` itself; a spike is only known two samples later (spikesDropped()).
  InputStatus addImu(const ImuSample& sample);
  InputStatus addFrame(const FeatureFrame& frame);

  // The oldest frame whose IMU coverage is complete (a released IMU sample at or after its
  // time + td), with the IMU samples from the previous popped frame's time (or the first IMU
  // sample) to the frame's time + td, interpolated at both ends; for the first frame at the
  // first IMU sample's time, that one sample. Empty when not yet available.
  std::optional<SynchronizedMeasurement> pop(double td);

  // Forgets everything (after a reset of the estimator).
  void clear();

  size_t pendingFrames() const { return frames_.size(); }
  size_t spikesDropped() const { return spikes_dropped_; }
  // Frames that waited for the IMU stream (addFrame) and were taken before its first sample.
  size_t framesBeforeImuDropped() const { return frames_before_imu_dropped_; }
  const ImuInputLimits& limits() const { return limits_; }
  // The last accepted IMU sample's time (judged for spikes or not).
  const std::optional<double>& lastImuTime() const { return last_imu_time_; }
  // Median sample period of the recent stream (s); 0 before two samples.
  double nominalImuPeriod() const { return nominal_period_; }

 private:
  // Judges the oldest unjudged sample once two newer ones are there (or `flush`), releasing it
  // to imu_ unless it is a spike.
  void judgeUnjudged(bool flush);
  void release(ImuSample sample);
  void updateNominalPeriod(double dt);

  ImuInputLimits limits_;
  std::deque<ImuSample> imu_;       // released samples, waiting for frames
  std::deque<ImuSample> unjudged_;  // accepted samples not yet judged for spikes
  std::deque<ImuSample> judged_;    // the last two judged samples (left neighbours)
  std::deque<FeatureFrame> frames_;
  std::optional<double> last_imu_time_;       // the last accepted sample (judged or not)
  std::optional<double> last_released_time_;
  std::optional<double> last_frame_time_;
  std::optional<ImuSample> carry_;  // the interpolated sample at the last popped frame's time
  std::array<double, 15> recent_periods_{};
  size_t recent_period_count_ = 0;
  double nominal_period_ = 0.0;
  size_t spikes_dropped_ = 0;
  size_t frames_before_imu_dropped_ = 0;
};

// Linear interpolation of two IMU samples at time t (a.t <= t <= b.t); the result lies in b's
// interval, so it takes b's bridged_gap.
ImuSample interpolate(const ImuSample& a, const ImuSample& b, double t);

}  // namespace vins_estimator
