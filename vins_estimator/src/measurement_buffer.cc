#include "vins_estimator/measurement_buffer.h"

#include <cmath>

namespace vins_estimator {

const char* toString(InputStatus status) {
  switch (status) {
    case InputStatus::kAccepted: return "accepted";
    case InputStatus::kDroppedNonFinite: return "dropped: non-finite value";
    case InputStatus::kDroppedDuplicate: return "dropped: duplicated timestamp";
    case InputStatus::kDroppedOutOfOrder: return "dropped: timestamp older than the previous one";
    case InputStatus::kAcceptedAfterGap: return "accepted after a gap: the estimator must reset";
    case InputStatus::kDroppedBeforeImu: return "dropped: frame older than the first IMU sample";
  }
  return "unknown";
}

ImuSample interpolate(const ImuSample& a, const ImuSample& b, double t) {
  const double span = b.t - a.t;
  const double w = span > 0.0 ? (t - a.t) / span : 0.0;
  ImuSample s;
  s.t = t;
  s.acc = (1.0 - w) * a.acc + w * b.acc;
  s.gyr = (1.0 - w) * a.gyr + w * b.gyr;
  return s;
}

InputStatus MeasurementBuffer::addImu(const ImuSample& sample) {
  if (!std::isfinite(sample.t) || !sample.acc.allFinite() || !sample.gyr.allFinite()) {
    return InputStatus::kDroppedNonFinite;
  }
  InputStatus status = InputStatus::kAccepted;
  if (last_imu_time_) {
    if (sample.t == *last_imu_time_) return InputStatus::kDroppedDuplicate;
    if (sample.t < *last_imu_time_) return InputStatus::kDroppedOutOfOrder;
    if (sample.t - *last_imu_time_ > max_imu_gap_) status = InputStatus::kAcceptedAfterGap;
  }
  last_imu_time_ = sample.t;
  imu_.push_back(sample);
  return status;
}

InputStatus MeasurementBuffer::addFrame(const FeatureFrame& frame) {
  if (!std::isfinite(frame.timestamp)) return InputStatus::kDroppedNonFinite;
  for (const FeaturePoint& p : frame.points) {
    if (!p.normalized.allFinite() || !p.pixel.allFinite() || !p.velocity.allFinite()) {
      return InputStatus::kDroppedNonFinite;
    }
  }
  if (last_frame_time_) {
    if (frame.timestamp == *last_frame_time_) return InputStatus::kDroppedDuplicate;
    if (frame.timestamp < *last_frame_time_) return InputStatus::kDroppedOutOfOrder;
  }
  if (!last_imu_time_) return InputStatus::kDroppedBeforeImu;
  last_frame_time_ = frame.timestamp;
  frames_.push_back(frame);
  return InputStatus::kAccepted;
}

std::optional<SynchronizedMeasurement> MeasurementBuffer::pop(double td) {
  while (!frames_.empty()) {
    const double t_frame = frames_.front().timestamp + td;
    if (imu_.empty() || imu_.back().t < t_frame) return std::nullopt;  // wait for more IMU
    const double t_start = carry_ ? carry_->t : imu_.front().t;
    if (t_frame <= t_start) {
      // Taken before the IMU coverage starts (or at the previous frame's time): unusable.
      frames_.pop_front();
      continue;
    }
    SynchronizedMeasurement m;
    m.frame = std::move(frames_.front());
    frames_.pop_front();
    if (carry_) m.imu.push_back(*carry_);
    // Samples strictly before the frame time are consumed; the first one at/after it is kept
    // for the next interval and used to interpolate the end sample.
    while (imu_.front().t < t_frame) {
      // A sample at exactly the previous frame's time is already there as the carried sample.
      if (m.imu.empty() || imu_.front().t > m.imu.back().t) m.imu.push_back(imu_.front());
      imu_.pop_front();
    }
    const ImuSample& after = imu_.front();
    const ImuSample end = m.imu.empty() ? after : interpolate(m.imu.back(), after, t_frame);
    ImuSample at_frame = end;
    at_frame.t = t_frame;
    m.imu.push_back(at_frame);
    carry_ = at_frame;
    return m;
  }
  return std::nullopt;
}

void MeasurementBuffer::clear() {
  imu_.clear();
  frames_.clear();
  last_imu_time_.reset();
  last_frame_time_.reset();
  carry_.reset();
}

}  // namespace vins_estimator
