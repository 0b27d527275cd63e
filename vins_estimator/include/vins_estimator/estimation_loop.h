// The estimator's input loop, shared by the ROS node and the offline bag runner so both process
// the same inputs in the same order: IMU samples and feature frames go into a MeasurementBuffer,
// every frame whose IMU coverage is complete is processed right away (oldest first), the
// trajectory is written to vins_result_no_loop.csv and a callback sees each processed frame.
// The bad-input policy lives here, in one place: the buffer drops bad IMU samples and bridges
// short gaps; a gap too long to bridge resets the estimator (which re-anchors its next
// initialization to the last trusted pose); a clock jump both streams share is taken out of the
// stamps (ClockJumpDetector: needs the messages' arrival times). Not thread-safe: one thread
// feeds it.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <variant>

#include "vins_estimator/clock_jump_detector.h"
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
  bool held = false;             // held back until a suspected clock jump is decided
  double clock_jump = 0.0;       // > 0: a clock jump of this many s, shared by both streams
  size_t spikes_dropped = 0;     // IMU spikes dropped while taking this input
  // Frames that had waited for the IMU stream, dropped because it started after them.
  size_t frames_before_imu_dropped = 0;
  double imu_gap = 0.0;          // s: the gap before an IMU sample accepted after one
};

// Counts of what the input streams did, for diagnostics (indexed by InputStatus).
struct InputStatistics {
  static constexpr size_t kStatusCount = static_cast<size_t>(InputStatus::kDroppedBeforeImu) + 1;
  std::array<size_t, kStatusCount> imu{};
  std::array<size_t, kStatusCount> frames{};
  size_t imu_spikes = 0;
  size_t clock_jumps = 0;
  size_t tracker_restarts = 0;  // soft: the window's features dropped, no reset
  double last_clock_jump = 0.0;  // s
  double last_imu_gap = 0.0;     // s, the last bridged or resetting gap
  double last_imu_gap_at = -std::numeric_limits<double>::infinity();  // its stamp (IMU clock)
  size_t imuCount(InputStatus s) const { return imu[static_cast<size_t>(s)]; }
  size_t frameCount(InputStatus s) const { return frames[static_cast<size_t>(s)]; }
};

class EstimationLoop {
 public:
  using FrameCallback = std::function<void(const ProcessedFrame&, const Estimator&)>;
  // The newest state as soon as a frame's window solve ends (Estimator::SolvedCallback), with
  // the frame's stamp as given to addFrame: for output that must not wait for the bookkeeping.
  using SolvedCallback = std::function<void(int64_t stamp_ns, const BodyState& newest,
                                            const std::optional<StateCovariance>& covariance)>;

  // Truncates params.result_csv. Throws std::runtime_error when it cannot be opened.
  explicit EstimationLoop(const EstimatorParams& params, FrameCallback on_frame = {},
                          SolvedCallback on_solved = {});
  ~EstimationLoop();

  // Bad samples are dropped and short gaps bridged (MeasurementBuffer); a gap over the bridging
  // limit resets the estimator (the sample after it starts the new IMU stream). `arrival` (s):
  // when the message arrived (receipt or bag record time); NaN: unknown (no clock-jump check).
  InputOutcome addImu(const ImuSample& sample,
                      double arrival = std::numeric_limits<double>::quiet_NaN());
  // `stamp_ns` is the frame's stamp in integer nanoseconds (written to the CSV as is, also after
  // a clock jump, so outputs keep the stamps of the inputs they belong to).
  InputOutcome addFrame(const FeatureFrame& frame, int64_t stamp_ns,
                        double arrival = std::numeric_limits<double>::quiet_NaN());
  // The tracker restarted its tracks: the estimator drops its features and carries on
  // (Estimator::restartTracks); before initialization everything buffered is forgotten. A stream
  // that really starts over goes back in time, which resets everything (kAcceptedNewStream).
  void restart();
  // A loop match from the pose graph, for the next solve (Estimator::setRelocalization).
  void setRelocalization(RelocalizationRequest request);

  const Estimator& estimator() const { return *estimator_; }
  const EstimatorParams& params() const { return params_; }

  // Exact nanosecond stamp of a recently processed frame whose image time is within 1 ms of
  // `image_time` (s); otherwise image_time rounded to nanoseconds.
  int64_t stampNsOf(double image_time) const;

  // A buffered frame waits for the IMU samples that cover it.
  bool waitingForImu() const { return buffer_.pendingFrames() > 0; }

  size_t framesProcessed() const { return frames_processed_; }
  // Long IMU gaps, new streams, restarts before initialization.
  size_t inputResets() const { return input_resets_; }
  size_t failureResets() const { return failure_resets_; }  // the estimator's own failure resets
  size_t writeFailures() const { return write_failures_; }  // CSV lines that could not be written
  const InputStatistics& inputStatistics() const { return statistics_; }
  const MeasurementBuffer& buffer() const { return buffer_; }
  // Seconds subtracted from the input stamps since the clock jumps recognized so far.
  double clockShift() const { return clock_.shift(); }
  size_t posesWritten() const { return result_writer_.linesWritten(); }

 private:
  struct HeldFrame {
    FeatureFrame frame;
    int64_t stamp_ns;
  };
  using HeldInput = std::variant<ImuSample, HeldFrame>;

  // Applies the clock verdict for one input: holds it, or processes it (after the held ones).
  InputOutcome admit(HeldInput input, ClockJumpDetector::Verdict verdict);
  InputOutcome takeImu(ImuSample sample);
  InputOutcome takeFrame(FeatureFrame frame, int64_t stamp_ns);
  void processReadyFrames();
  void resetAll();
  int64_t takePendingStamp(double image_time);

  EstimatorParams params_;
  FrameCallback on_frame_;
  SolvedCallback on_solved_;
  std::unique_ptr<Estimator> estimator_;
  int64_t processing_stamp_ns_ = 0;  // the frame inside Estimator::process, for on_solved_
  MeasurementBuffer buffer_;
  ClockJumpDetector clock_;
  std::deque<HeldInput> held_;  // inputs held while a clock jump is being decided
  // (first stamp on the new clock as stamped, jump): to map relocalization requests' stamps.
  std::deque<std::pair<double, double>> clock_jumps_;
  InputStatistics statistics_;
  ResultWriter result_writer_;
  std::deque<std::pair<double, int64_t>> pending_stamps_;  // accepted frames not yet processed
  std::deque<std::pair<double, int64_t>> recent_stamps_;   // the last processed frames
  size_t frames_processed_ = 0;
  size_t input_resets_ = 0;
  size_t failure_resets_ = 0;
  size_t write_failures_ = 0;
};

}  // namespace vins_estimator
