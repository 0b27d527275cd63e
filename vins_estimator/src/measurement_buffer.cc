#include "vins_estimator/measurement_buffer.h"

#include <algorithm>
#include <cmath>

namespace vins_estimator {

const char* toString(InputStatus status) {
  switch (status) {
    case InputStatus::kAccepted: return "accepted";
    case InputStatus::kAcceptedBridged: return "accepted after a gap: bridged";
    case InputStatus::kAcceptedAfterGap: return "accepted after a gap: the estimator must reset";
    case InputStatus::kAcceptedNewStream:
      return "accepted as a new stream (time went back): the estimator must reset";
    case InputStatus::kDroppedNonFinite: return "dropped: non-finite value";
    case InputStatus::kDroppedOutOfRange: return "dropped: value beyond the sensor's range";
    case InputStatus::kDroppedSpike: return "dropped: spike (inconsistent with its neighbours)";
    case InputStatus::kDroppedDuplicate: return "dropped: duplicated timestamp";
    case InputStatus::kDroppedOutOfOrder: return "dropped: timestamp older than the previous one";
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
  s.bridged_gap = b.bridged_gap;
  return s;
}

bool withinRange(const ImuSample& sample, const ImuInputLimits& limits) {
  return sample.acc.cwiseAbs().maxCoeff() <= limits.acc_range &&
         sample.gyr.cwiseAbs().maxCoeff() <= limits.gyr_range;
}

InputStatus MeasurementBuffer::addImu(const ImuSample& sample) {
  if (!std::isfinite(sample.t) || !sample.acc.allFinite() || !sample.gyr.allFinite()) {
    return InputStatus::kDroppedNonFinite;
  }
  if (!withinRange(sample, limits_)) return InputStatus::kDroppedOutOfRange;
  InputStatus status = InputStatus::kAccepted;
  if (last_imu_time_) {
    if (sample.t == *last_imu_time_) return InputStatus::kDroppedDuplicate;
    if (sample.t < *last_imu_time_ - kNewStreamJump) return InputStatus::kAcceptedNewStream;
    if (sample.t < *last_imu_time_) return InputStatus::kDroppedOutOfOrder;
    const double gap = sample.t - *last_imu_time_;
    if (gap > limits_.max_bridged_gap) {
      status = InputStatus::kAcceptedAfterGap;
    } else if (nominal_period_ > 0.0 && gap > kGapPeriods * nominal_period_) {
      status = InputStatus::kAcceptedBridged;
    }
  }
  last_imu_time_ = sample.t;
  ImuSample accepted = sample;
  accepted.bridged_gap = 0.0;
  unjudged_.push_back(accepted);
  judgeUnjudged(false);
  return status;
}

void MeasurementBuffer::judgeUnjudged(bool flush) {
  while (unjudged_.size() >= 3 || (flush && !unjudged_.empty())) {
    const ImuSample candidate = unjudged_.front();
    // Neighbours close in time only: across a gap the signal may have changed for real.
    const double reach = 4.0 * std::max(nominal_period_, 1e-3);
    std::array<const ImuSample*, 5> group{&candidate};  // no allocation: 200 calls a second
    size_t n = 1;
    for (const ImuSample& s : judged_) {
      if (candidate.t - s.t <= reach) group[n++] = &s;
    }
    for (size_t i = 1; i < unjudged_.size() && i <= 2; ++i) {
      if (unjudged_[i].t - candidate.t <= reach) group[n++] = &unjudged_[i];
    }
    bool spike = false;
    if (n >= 3) {
      std::array<double, 5> values{};
      for (int axis = 0; axis < 6 && !spike; ++axis) {
        const auto value = [axis](const ImuSample* s) {
          return axis < 3 ? s->acc[axis] : s->gyr[axis - 3];
        };
        for (size_t k = 0; k < n; ++k) values[k] = value(group[k]);
        std::nth_element(values.begin(), values.begin() + n / 2, values.begin() + n);
        const double median = values[n / 2];
        spike = std::abs(value(&candidate) - median) > (axis < 3 ? kSpikeAcc : kSpikeGyr);
      }
    }
    unjudged_.pop_front();
    if (spike) {
      ++spikes_dropped_;
      continue;
    }
    release(candidate);
  }
}

void MeasurementBuffer::updateNominalPeriod(double dt) {
  recent_periods_[recent_period_count_ % recent_periods_.size()] = dt;
  ++recent_period_count_;
  const size_t n = std::min(recent_period_count_, recent_periods_.size());
  std::array<double, 15> sorted = recent_periods_;
  std::nth_element(sorted.begin(), sorted.begin() + n / 2, sorted.begin() + n);
  nominal_period_ = sorted[n / 2];
}

void MeasurementBuffer::release(ImuSample sample) {
  if (last_released_time_) {
    const double dt = sample.t - *last_released_time_;
    if (nominal_period_ > 0.0 && dt > kGapPeriods * nominal_period_) sample.bridged_gap = dt;
    updateNominalPeriod(dt);
  }
  last_released_time_ = sample.t;
  judged_.push_back(sample);
  if (judged_.size() > 2) judged_.pop_front();
  imu_.push_back(sample);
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
    if (frame.timestamp < *last_frame_time_ - kNewStreamJump) {
      return InputStatus::kAcceptedNewStream;
    }
    if (frame.timestamp < *last_frame_time_) return InputStatus::kDroppedOutOfOrder;
  }
  // Before the IMU stream has started the first frame waits for it: camera and IMU may start on
  // the same stamp (EuRoC's do), and pop() drops the frame if the IMU starts later. Any further
  // frame before the first sample is dropped here.
  if (!last_imu_time_ && !frames_.empty()) return InputStatus::kDroppedBeforeImu;
  last_frame_time_ = frame.timestamp;
  frames_.push_back(frame);
  return InputStatus::kAccepted;
}

std::optional<SynchronizedMeasurement> MeasurementBuffer::pop(double td) {
  while (!frames_.empty()) {
    const double t_frame = frames_.front().timestamp + td;
    if (imu_.empty() || imu_.back().t < t_frame) return std::nullopt;  // wait for more IMU
    const double t_start = carry_ ? carry_->t : imu_.front().t;
    // A frame needs the IMU since the previous frame's time; the first one only needs the IMU to
    // have started by its time (it starts the window: nothing is integrated up to it).
    const bool covered = carry_ ? t_frame > t_start : t_frame >= t_start;
    if (!covered) {
      // Taken before the IMU coverage starts (or at the previous frame's time): unusable.
      if (!carry_) ++frames_before_imu_dropped_;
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
  unjudged_.clear();
  judged_.clear();
  frames_.clear();
  last_imu_time_.reset();
  last_released_time_.reset();
  last_frame_time_.reset();
  carry_.reset();
  recent_period_count_ = 0;
  nominal_period_ = 0.0;
}

}  // namespace vins_estimator
