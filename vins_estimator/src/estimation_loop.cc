#include "vins_estimator/estimation_loop.h"

#include <chrono>
#include <cmath>

#include "vins_estimator/output/extrinsic_writer.h"

namespace vins_estimator {

namespace {
// More than a sliding window of frames, so keyframe stamps are always found.
constexpr size_t kRecentStamps = 64;
constexpr double kStampMatchTolerance = 1e-3;  // s
}  // namespace

EstimationLoop::EstimationLoop(const EstimatorParams& params, FrameCallback on_frame,
                               SolvedCallback on_solved)
    : params_(params),
      on_frame_(std::move(on_frame)),
      on_solved_(std::move(on_solved)),
      estimator_(std::make_unique<Estimator>(params)),
      buffer_(params.imu_limits),
      result_writer_(params.result_csv) {
  if (on_solved_) {
    estimator_->setSolvedCallback(
        [this](const BodyState& newest, const std::optional<StateCovariance>& covariance) {
          on_solved_(processing_stamp_ns_, newest, covariance);
        });
  }
}

EstimationLoop::~EstimationLoop() = default;

InputOutcome EstimationLoop::addImu(const ImuSample& sample, double arrival) {
  return admit(sample, clock_.observe(ClockJumpDetector::Stream::kImu, sample.t, arrival));
}

InputOutcome EstimationLoop::addFrame(const FeatureFrame& frame, int64_t stamp_ns,
                                      double arrival) {
  return admit(HeldFrame{frame, stamp_ns},
               clock_.observe(ClockJumpDetector::Stream::kCamera, frame.timestamp, arrival));
}

InputOutcome EstimationLoop::admit(HeldInput input, ClockJumpDetector::Verdict verdict) {
  using Verdict = ClockJumpDetector::Verdict;
  if (verdict == Verdict::kHold) {
    held_.push_back(std::move(input));
    InputOutcome outcome;
    outcome.held = true;
    return outcome;
  }
  if (verdict == Verdict::kConfirmed) {
    ++statistics_.clock_jumps;
    statistics_.last_clock_jump = clock_.lastJump();
    // The first input on the new clock, as stamped (inputs are held unshifted).
    const HeldInput& first = held_.empty() ? input : held_.front();
    const double first_stamp = std::holds_alternative<ImuSample>(first)
                                   ? std::get<ImuSample>(first).t
                                   : std::get<HeldFrame>(first).frame.timestamp;
    clock_jumps_.emplace_back(first_stamp, clock_.lastJump());
  }
  const size_t waiting_dropped_before = buffer_.framesBeforeImuDropped();
  // Held inputs come first (they arrived first), with the shift as decided now.
  InputOutcome released;
  while (!held_.empty()) {
    HeldInput held = std::move(held_.front());
    held_.pop_front();
    const InputOutcome o = std::holds_alternative<ImuSample>(held)
                               ? takeImu(std::get<ImuSample>(held))
                               : takeFrame(std::move(std::get<HeldFrame>(held).frame),
                                           std::get<HeldFrame>(held).stamp_ns);
    released.estimator_reset = released.estimator_reset || o.estimator_reset;
    released.spikes_dropped += o.spikes_dropped;
  }
  InputOutcome outcome = std::holds_alternative<ImuSample>(input)
                             ? takeImu(std::get<ImuSample>(input))
                             : takeFrame(std::move(std::get<HeldFrame>(input).frame),
                                         std::get<HeldFrame>(input).stamp_ns);
  outcome.estimator_reset = outcome.estimator_reset || released.estimator_reset;
  outcome.spikes_dropped += released.spikes_dropped;
  // Frames that waited for the IMU leave the buffer while it takes either kind of input.
  outcome.frames_before_imu_dropped = buffer_.framesBeforeImuDropped() - waiting_dropped_before;
  statistics_.frames[static_cast<size_t>(InputStatus::kDroppedBeforeImu)] +=
      outcome.frames_before_imu_dropped;
  if (verdict == Verdict::kConfirmed) outcome.clock_jump = clock_.lastJump();
  return outcome;
}

InputOutcome EstimationLoop::takeImu(ImuSample sample) {
  sample.t -= clock_.shift();
  InputOutcome outcome;
  const size_t spikes_before = buffer_.spikesDropped();
  const double previous = buffer_.lastImuTime().value_or(sample.t);
  outcome.status = buffer_.addImu(sample);
  switch (outcome.status) {
    case InputStatus::kAccepted:
      processReadyFrames();
      break;
    case InputStatus::kAcceptedBridged:
      outcome.imu_gap = sample.t - previous;
      processReadyFrames();
      break;
    case InputStatus::kAcceptedAfterGap:
      // Frames inside the gap cannot be integrated: drop them; this sample starts a new stream.
      outcome.imu_gap = sample.t - previous;
      [[fallthrough]];
    case InputStatus::kAcceptedNewStream:
      resetAll();
      buffer_.addImu(sample);
      outcome.estimator_reset = true;
      break;
    default:
      break;  // dropped: the hole is bridged, the stream goes on
  }
  if (outcome.imu_gap > 0.0) {
    statistics_.last_imu_gap = outcome.imu_gap;
    statistics_.last_imu_gap_at = sample.t;
  }
  outcome.spikes_dropped = buffer_.spikesDropped() - spikes_before;
  statistics_.imu_spikes += outcome.spikes_dropped;
  ++statistics_.imu[static_cast<size_t>(outcome.status)];
  return outcome;
}

InputOutcome EstimationLoop::takeFrame(FeatureFrame frame, int64_t stamp_ns) {
  frame.timestamp -= clock_.shift();
  InputOutcome outcome;
  outcome.status = buffer_.addFrame(frame);
  if (outcome.status == InputStatus::kAcceptedNewStream) {
    ++statistics_.frames[static_cast<size_t>(outcome.status)];
    resetAll();
    outcome.estimator_reset = true;
    outcome.status = buffer_.addFrame(frame);
  }
  if (outcome.status == InputStatus::kAccepted) {
    pending_stamps_.emplace_back(frame.timestamp, stamp_ns);
    processReadyFrames();
  }
  ++statistics_.frames[static_cast<size_t>(outcome.status)];
  return outcome;
}

void EstimationLoop::setRelocalization(RelocalizationRequest request) {
  // The request names its keyframe by the stamp of the keyframe's message (the input's clock):
  // take out the clock jumps that stamp lies after.
  for (const auto& [first_stamp, shift] : clock_jumps_) {
    if (request.timestamp >= first_stamp - 1e-9) request.timestamp -= shift;
  }
  estimator_->setRelocalization(request);
}

void EstimationLoop::restart() {
  if (!estimator_->initialized()) {
    resetAll();
    return;
  }
  estimator_->restartTracks();
  ++statistics_.tracker_restarts;
}

void EstimationLoop::resetAll() {
  estimator_->reset();
  buffer_.clear();
  pending_stamps_.clear();
  ++input_resets_;
}

int64_t EstimationLoop::takePendingStamp(double image_time) {
  // The buffer silently drops frames that precede its IMU coverage: skip their stamps.
  while (!pending_stamps_.empty() && pending_stamps_.front().first < image_time) {
    pending_stamps_.pop_front();
  }
  if (!pending_stamps_.empty() && pending_stamps_.front().first == image_time) {
    const int64_t stamp_ns = pending_stamps_.front().second;
    pending_stamps_.pop_front();
    return stamp_ns;
  }
  return std::llround(image_time * 1e9);
}

int64_t EstimationLoop::stampNsOf(double image_time) const {
  for (auto it = recent_stamps_.rbegin(); it != recent_stamps_.rend(); ++it) {
    if (std::abs(it->first - image_time) <= kStampMatchTolerance) return it->second;
  }
  return std::llround(image_time * 1e9);
}

void EstimationLoop::processReadyFrames() {
  while (std::optional<SynchronizedMeasurement> m = buffer_.pop(estimator_->timeOffset())) {
    ProcessedFrame out;
    out.stamp = m->frame.timestamp;
    out.stamp_ns = takePendingStamp(out.stamp);
    processing_stamp_ns_ = out.stamp_ns;
    const auto start = std::chrono::steady_clock::now();
    out.report = estimator_->process(*m);
    out.process_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
            .count();
    ++frames_processed_;
    if (out.report.outcome == FrameOutcome::kFailureReset) ++failure_resets_;

    recent_stamps_.emplace_back(out.stamp, out.stamp_ns);
    if (recent_stamps_.size() > kRecentStamps) recent_stamps_.pop_front();

    if (estimator_->hasPose()) {
      if (!result_writer_.write(out.stamp_ns, estimator_->latestState())) ++write_failures_;
    }
    if (estimator_->initialized()) {
      if (params_.extrinsic_mode != ExtrinsicMode::kFixed) {
        try {
          writeExtrinsic(params_.extrinsic_csv, estimator_->extrinsicRotation(),
                         estimator_->extrinsicTranslation());
        } catch (const std::runtime_error&) {
          ++write_failures_;
        }
      }
    }
    if (on_frame_) on_frame_(out, *estimator_);
  }
}

}  // namespace vins_estimator
