#include "vins_estimator/clock_jump_detector.h"

#include <cmath>

namespace vins_estimator {

double ClockJumpDetector::stampJump(const StreamClock& clock, double stamp) {
  return clock.stamp ? stamp - *clock.stamp - clock.period : 0.0;
}

void ClockJumpDetector::track(StreamClock& clock, double stamp, double offset) {
  if (clock.stamp) {
    const double step = stamp - *clock.stamp;
    // The spacing of regular messages; steps at a jump or a gap do not move it.
    if (step > 0.0 && (clock.period == 0.0 || step < 3.0 * clock.period)) {
      clock.period = clock.period == 0.0 ? step : 0.9 * clock.period + 0.1 * step;
    }
  }
  clock.stamp = stamp;
  clock.offset = offset;
}

ClockJumpDetector::Verdict ClockJumpDetector::observe(Stream stream, double stamp,
                                                      double arrival) {
  if (!std::isfinite(arrival) || !std::isfinite(stamp)) return Verdict::kPass;
  StreamClock& clock = streams_[static_cast<int>(stream)];
  const double offset = stamp - arrival;
  const double jump = clock.offset ? offset - *clock.offset : 0.0;

  if (pending_) {
    if (stream == pending_->stream) {
      track(clock, stamp, offset);
      if (arrival - pending_->arrival > kConfirmWindow) {
        pending_.reset();  // the other stream never followed
        return Verdict::kRejected;
      }
      return Verdict::kHold;
    }
    if (jump > kMinJump && std::abs(jump - pending_->jump) <= kAgreement) {
      // The IMU's stamps measure the jump best (the finer spacing).
      const double stamp_jump =
          stream == Stream::kImu ? stampJump(clock, stamp) : pending_->stamp_jump;
      shift_ += stamp_jump;
      last_jump_ = stamp_jump;
      ++jumps_;
      pending_.reset();
      track(clock, stamp, offset);
      return Verdict::kConfirmed;
    }
    track(clock, stamp, offset);
    if (arrival - pending_->arrival > kConfirmWindow) {
      pending_.reset();
      return Verdict::kRejected;
    }
    return Verdict::kPass;  // still a message from before the other stream's jump
  }

  if (jump > kMinJump) {
    pending_ = PendingJump{stream, jump, arrival, stampJump(clock, stamp)};
    track(clock, stamp, offset);
    return Verdict::kHold;
  }
  track(clock, stamp, offset);
  return Verdict::kPass;
}

void ClockJumpDetector::clear() {
  streams_ = {};
  pending_.reset();
  shift_ = 0.0;
  last_jump_ = 0.0;
  jumps_ = 0;
}

}  // namespace vins_estimator
