// The estimator's input loop, shared by the ROS node and the offline bag runner so both process
// the same inputs in the same order: IMU samples and feature frames go into a MeasurementBuffer,
// every frame whose IMU coverage is complete is processed right away (oldest first), the
// trajectory is written to vins_result_no_loop.csv and a callback sees each processed frame.
// Bad input (IMU gaps, non-finite IMU values) resets the estimator here, in one place.
// Not thread-safe: one thread feeds it.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "vins_estimator/estimator.h"
#include "vins_estimator/measurement_buffer.h"
#include "vins_estimator/output/result_writer.h"

namespace vins_estimator {

// One frame the estimator processed; handed to the frame callback right after
// Estimator::process, while the estimator's accessors describe this frame.
struct ProcessedFrame {
  int64_t stamp_ns = 0;     // image stamp (camera clock), exactly as given to addFrame
  double stamp = 0.0;       // the same in seconds
  FrameReport report;
  double process_ms = 0.0;  // wall time of Estimator::process
};

// What became of one input, for the caller's log.
struct InputOutcome {
  InputStatus status = InputStatus::kAccepted;
  bool estimator_reset = false;  // the input forced a reset of the estimator and the buffer
};

class EstimationLoop {
 public:
  using FrameCallback = std::function<void(const ProcessedFrame&, const Estimator&)>;

  // Truncates params.result_csv. Throws std::runtime_error when it cannot be opened.
  explicit EstimationLoop(const EstimatorParams& params, FrameCallback on_frame = {});
  ~EstimationLoop();

  // Duplicated / older samples are dropped; a gap over the buffer's limit or a non-finite value
  // resets the estimator (the sample after a gap starts the new IMU stream).
  InputOutcome addImu(const ImuSample& sample);
  // `stamp_ns` is the frame's stamp in integer nanoseconds (written to the CSV as is).
  InputOutcome addFrame(const FeatureFrame& frame, int64_t stamp_ns);
  // Resets the estimator and forgets all buffered input (the tracker restarted its tracks).
  void restart();
  // A loop match from the pose graph, for the next solve (Estimator::setRelocalization).
  void setRelocalization(const RelocalizationRequest& request) {
    estimator_->setRelocalization(request);
  }

  const Estimator& estimator() const { return *estimator_; }
  const EstimatorParams& params() const { return params_; }

  // Exact nanosecond stamp of a recently processed frame whose image time is within 1 ms of
  // `image_time` (s); otherwise image_time rounded to nanoseconds.
  int64_t stampNsOf(double image_time) const;

  // A buffered frame waits for the IMU samples that cover it.
  bool waitingForImu() const { return buffer_.pendingFrames() > 0; }

  size_t framesProcessed() const { return frames_processed_; }
  size_t inputResets() const { return input_resets_; }      // gaps, non-finite IMU, restarts
  size_t failureResets() const { return failure_resets_; }  // the estimator's own failure resets
  size_t writeFailures() const { return write_failures_; }  // CSV lines that could not be written
  size_t posesWritten() const { return result_writer_.linesWritten(); }

 private:
  void processReadyFrames();
  void resetAll();
  int64_t takePendingStamp(double image_time);

  EstimatorParams params_;
  FrameCallback on_frame_;
  std::unique_ptr<Estimator> estimator_;
  MeasurementBuffer buffer_;
  ResultWriter result_writer_;
  std::deque<std::pair<double, int64_t>> pending_stamps_;  // accepted frames not yet processed
  std::deque<std::pair<double, int64_t>> recent_stamps_;   // the last processed frames
  size_t frames_processed_ = 0;
  size_t input_resets_ = 0;
  size_t failure_resets_ = 0;
  size_t write_failures_ = 0;
};

}  // namespace vins_estimator
