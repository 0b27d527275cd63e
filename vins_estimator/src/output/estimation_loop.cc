#include "vins_estimator/output/estimation_loop.h"

#include <chrono>
#include <cmath>

#include "vins_estimator/output/extrinsic_writer.h"

namespace vins_estimator {

namespace {
// More than a sliding window of frames, so keyframe stamps are always found.
constexpr size_t kRecentStamps = 64;
constexpr double kStampMatchTolerance = 1e-3;  // s
}  // namespace

EstimationLoop::EstimationLoop(const EstimatorParams& params, FrameCallback on_frame)
    : params_(params),
      on_frame_(std::move(on_frame)),
      estimator_(std::make_unique<Estimator>(params)),
      result_writer_(params.result_csv) {}

EstimationLoop::~EstimationLoop() = default;

InputOutcome EstimationLoop::addImu(const ImuSample& sample) {
  InputOutcome outcome;
  outcome.status = buffer_.addImu(sample);
  switch (outcome.status) {
    case InputStatus::kAccepted:
      processReadyFrames();
      break;
    case InputStatus::kAcceptedAfterGap:
      // Frames inside the gap cannot be integrated: drop them; this sample starts a new stream.
      resetAll();
      buffer_.addImu(sample);
      outcome.estimator_reset = true;
      break;
    case InputStatus::kDroppedNonFinite:
      resetAll();
      outcome.estimator_reset = true;
      break;
    default:
      break;  // duplicated or out of order: dropped, the stream goes on
  }
  return outcome;
}

InputOutcome EstimationLoop::addFrame(const FeatureFrame& frame, int64_t stamp_ns) {
  InputOutcome outcome;
  outcome.status = buffer_.addFrame(frame);
  if (outcome.status == InputStatus::kAccepted) {
    pending_stamps_.emplace_back(frame.timestamp, stamp_ns);
    processReadyFrames();
  }
  return outcome;
}

void EstimationLoop::restart() { resetAll(); }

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
    const auto start = std::chrono::steady_clock::now();
    out.report = estimator_->process(*m);
    out.process_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
            .count();
    ++frames_processed_;
    if (out.report.outcome == FrameOutcome::kFailureReset) ++failure_resets_;

    recent_stamps_.emplace_back(out.stamp, out.stamp_ns);
    if (recent_stamps_.size() > kRecentStamps) recent_stamps_.pop_front();

    if (estimator_->initialized()) {
      if (!result_writer_.write(out.stamp_ns, estimator_->latestState())) ++write_failures_;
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
