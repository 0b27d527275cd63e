// EstimationLoop: processing order (a frame is processed as soon as the IMU covers it, and the
// result does not depend on how IMU and frames interleave), exact stamps, and bad input: IMU
// duplicates / out-of-order samples dropped, gaps and non-finite values reset, frames before any
// IMU ignored. Uses featureless frames: the estimator stays uninitialized, nothing is written.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <vector>

#include "vins_estimator/estimation_loop.h"

namespace vins_estimator {
namespace {

// Parameters writing into a fresh temporary folder, removed at the end of the test.
struct TempOutput {
  EstimatorParams params;
  explicit TempOutput(const std::string& name) {
    params.output_path = (std::filesystem::temp_directory_path() /
                          ("vins_loop_" + std::to_string(::getpid()) + "_" + name + "/"))
                             .string();
    std::filesystem::create_directories(params.output_path);
    params.result_csv = params.output_path + "vins_result_no_loop.csv";
    params.extrinsic_csv = params.output_path + "extrinsic_parameter.csv";
    params.imu_topic = "/imu0";
    params.image_width = 752;
    params.image_height = 480;
  }
  ~TempOutput() { std::filesystem::remove_all(params.output_path); }
};

ImuSample resting(double t) {
  ImuSample s;
  s.t = t;
  s.acc = Eigen::Vector3d(0.0, 0.0, 9.81);
  return s;
}

FeatureFrame emptyFrame(double t) {
  FeatureFrame f;
  f.timestamp = t;
  return f;
}

int64_t nsOf(double t) { return std::llround(t * 1e9) + 7; }  // +7: not derivable from t

struct Recorder {
  std::vector<ProcessedFrame> frames;
  EstimationLoop::FrameCallback callback() {
    return [this](const ProcessedFrame& f, const Estimator&) { frames.push_back(f); };
  }
};

TEST(EstimationLoop, FrameIsProcessedOnceTheImuCoversIt) {
  Recorder recorder;
  TempOutput output("order");
  EstimationLoop loop(output.params, recorder.callback());
  for (int k = 0; k <= 18; ++k) loop.addImu(resting(10.0 + 0.005 * k));  // up to 10.09
  EXPECT_EQ(loop.addFrame(emptyFrame(10.1), nsOf(10.1)).status, InputStatus::kAccepted);
  EXPECT_TRUE(recorder.frames.empty()) << "the IMU does not reach the frame yet";
  loop.addImu(resting(10.095));
  EXPECT_TRUE(recorder.frames.empty());
  loop.addImu(resting(10.1));
  loop.addImu(resting(10.105));
  EXPECT_TRUE(recorder.frames.empty()) << "samples are released two samples later (spikes)";
  loop.addImu(resting(10.11));
  ASSERT_EQ(recorder.frames.size(), 1u);
  EXPECT_EQ(recorder.frames[0].stamp_ns, nsOf(10.1)) << "the stamp given to addFrame, exactly";
  EXPECT_EQ(loop.stampNsOf(10.1 + 1e-4), nsOf(10.1));
  EXPECT_EQ(loop.framesProcessed(), 1u);
}

// The node sees IMU and features interleaved by arrival, the offline runner in bag order: the
// processed frames must be the same.
TEST(EstimationLoop, InterleavingDoesNotChangeTheResult) {
  std::vector<double> imu_times, frame_times;
  for (int k = 0; k <= 400; ++k) imu_times.push_back(20.0 + 0.005 * k);
  for (int f = 1; f < 20; ++f) frame_times.push_back(20.0 + 0.1 * f + 0.0025);

  Recorder in_time_order, imu_first;
  {
    TempOutput output("interleave_a");
    EstimationLoop loop(output.params, in_time_order.callback());
    size_t f = 0;
    for (double t : imu_times) {
      while (f < frame_times.size() && frame_times[f] <= t) {
        loop.addFrame(emptyFrame(frame_times[f]), nsOf(frame_times[f]));
        ++f;
      }
      loop.addImu(resting(t));
    }
  }
  {
    TempOutput output("interleave_b");
    EstimationLoop loop(output.params, imu_first.callback());
    // All IMU of a second first, then that second's frames (a slow front end).
    size_t f = 0;
    for (size_t k = 0; k < imu_times.size(); ++k) {
      loop.addImu(resting(imu_times[k]));
      if (k % 200 == 199 || k + 1 == imu_times.size()) {
        while (f < frame_times.size() && frame_times[f] <= imu_times[k]) {
          loop.addFrame(emptyFrame(frame_times[f]), nsOf(frame_times[f]));
          ++f;
        }
      }
    }
  }
  ASSERT_EQ(in_time_order.frames.size(), frame_times.size());
  ASSERT_EQ(imu_first.frames.size(), frame_times.size());
  size_t differences = 0;
  for (size_t i = 0; i < frame_times.size(); ++i) {
    if (in_time_order.frames[i].stamp_ns != imu_first.frames[i].stamp_ns ||
        in_time_order.frames[i].report.outcome != imu_first.frames[i].report.outcome) {
      ++differences;
    }
  }
  std::printf("  figure: frames differing between interleavings = %zu (threshold 0)\n",
              differences);
  EXPECT_EQ(differences, 0u);
}

TEST(EstimationLoop, BadImuInput) {
  Recorder recorder;
  TempOutput output("bad_imu");
  EstimationLoop loop(output.params, recorder.callback());
  // Before any IMU: the first frame waits for it (dropped later, the IMU starts after it), the
  // next one is dropped.
  EXPECT_EQ(loop.addFrame(emptyFrame(28.9), nsOf(28.9)).status, InputStatus::kAccepted);
  EXPECT_EQ(loop.addFrame(emptyFrame(29.0), nsOf(29.0)).status, InputStatus::kDroppedBeforeImu);
  size_t waited_and_dropped = 0;
  InputOutcome first = loop.addImu(resting(30.0));
  EXPECT_EQ(first.status, InputStatus::kAccepted);
  waited_and_dropped += first.frames_before_imu_dropped;
  first = loop.addImu(resting(30.005));
  EXPECT_EQ(first.status, InputStatus::kAccepted);
  waited_and_dropped += first.frames_before_imu_dropped;

  InputOutcome o = loop.addImu(resting(30.005));
  EXPECT_EQ(o.status, InputStatus::kDroppedDuplicate);
  EXPECT_FALSE(o.estimator_reset);
  o = loop.addImu(resting(30.001));
  EXPECT_EQ(o.status, InputStatus::kDroppedOutOfOrder);
  EXPECT_FALSE(o.estimator_reset);
  EXPECT_EQ(loop.inputResets(), 0u);

  // A NaN sample is dropped and its hole bridged: no reset.
  ImuSample nan_sample = resting(30.01);
  nan_sample.gyr.y() = std::numeric_limits<double>::quiet_NaN();
  o = loop.addImu(nan_sample);
  waited_and_dropped += o.frames_before_imu_dropped;
  EXPECT_EQ(o.status, InputStatus::kDroppedNonFinite);
  EXPECT_FALSE(o.estimator_reset);
  EXPECT_EQ(loop.inputResets(), 0u);

  // A gap longer than the bridging limit resets; a frame inside it is never processed.
  const double gap = output.params.imu_limits.max_bridged_gap + 1.0;
  waited_and_dropped += loop.addImu(resting(30.015)).frames_before_imu_dropped;
  // Released once judged for spikes, the IMU starts after the waiting frame: it is reported.
  EXPECT_EQ(waited_and_dropped, 1u) << "the frame at 28.9 s";
  EXPECT_EQ(loop.inputStatistics().frames[static_cast<size_t>(InputStatus::kDroppedBeforeImu)],
            2u);
  loop.addFrame(emptyFrame(30.5), nsOf(30.5));
  o = loop.addImu(resting(30.015 + gap));
  EXPECT_EQ(o.status, InputStatus::kAcceptedAfterGap);
  EXPECT_TRUE(o.estimator_reset);
  EXPECT_NEAR(o.imu_gap, gap, 1e-9);
  EXPECT_EQ(loop.inputResets(), 1u);
  EXPECT_TRUE(recorder.frames.empty()) << "the frame in the gap cannot be integrated";

  // The sample after the gap started the new stream: the next frame is processed normally (once
  // two more samples have been judged for spikes).
  const double t = 30.015 + gap;
  loop.addFrame(emptyFrame(t + 0.005), nsOf(t + 0.005));
  for (int k = 1; k <= 4; ++k) loop.addImu(resting(t + 0.005 * k));
  ASSERT_EQ(recorder.frames.size(), 1u);
  EXPECT_EQ(recorder.frames[0].stamp_ns, nsOf(t + 0.005));
  std::printf("  figure: input resets after a NaN and a %.0f s gap = %zu (threshold 1)\n", gap,
              loop.inputResets());
}

// A forward jump of both streams' clocks (the messages keep arriving at the same pace) is taken
// out of the stamps: the estimator sees one continuous stream, the outputs keep the input stamps.
TEST(EstimationLoop, TakesOutASharedClockJump) {
  Recorder recorder;
  TempOutput output("clock_jump");
  EstimationLoop loop(output.params, recorder.callback());
  const double jump = 10.0, jump_at = 60.5;
  const auto stamp = [&](double arrival) { return arrival >= jump_at ? arrival + jump : arrival; };
  size_t frames_sent = 0;
  for (int k = 0; k <= 200; ++k) {
    const double arrival = 60.0 + 0.005 * k;
    loop.addImu(resting(stamp(arrival)), arrival);
    if (k % 20 == 10) {
      // The frame arrives a little after its image time.
      const double image_time = arrival - 0.002;
      loop.addFrame(emptyFrame(stamp(image_time)), nsOf(stamp(image_time)), arrival);
      ++frames_sent;
    }
  }
  std::printf("  figure: clock jump found = %.6f s (true %.1f)\n",
              loop.inputStatistics().last_clock_jump, jump);
  EXPECT_EQ(loop.inputStatistics().clock_jumps, 1u);
  EXPECT_NEAR(loop.clockShift(), jump, 1e-6);
  EXPECT_EQ(loop.inputResets(), 0u);
  EXPECT_EQ(loop.inputStatistics().imuCount(InputStatus::kAcceptedBridged), 0u);
  ASSERT_GE(recorder.frames.size(), frames_sent - 1);
  for (const ProcessedFrame& f : recorder.frames) {
    // Estimator time is continuous; the stamp is the input's.
    EXPECT_LT(f.stamp, jump_at + 1.1);
    EXPECT_EQ(f.stamp_ns, nsOf(stamp(f.stamp)));
  }
}

// A jump on one stream only is a gap of that stream, not a clock jump.
TEST(EstimationLoop, OneStreamJumpingIsNotAClockJump) {
  Recorder recorder;
  TempOutput output("one_stream_jump");
  EstimationLoop loop(output.params, recorder.callback());
  for (int k = 0; k <= 400; ++k) {
    const double arrival = 70.0 + 0.005 * k;
    // The IMU stamps jump by 3 s at 70.5 s (a gap replayed fast); the camera's do not.
    loop.addImu(resting(arrival >= 70.5 ? arrival + 3.0 : arrival), arrival);
    if (k % 20 == 10) loop.addFrame(emptyFrame(arrival - 0.002), nsOf(arrival - 0.002), arrival);
  }
  EXPECT_EQ(loop.inputStatistics().clock_jumps, 0u);
  EXPECT_EQ(loop.clockShift(), 0.0);
  EXPECT_EQ(loop.inputStatistics().imuCount(InputStatus::kAcceptedBridged), 1u);
}

TEST(EstimationLoop, RestartForgetsBufferedInput) {
  Recorder recorder;
  TempOutput output("restart");
  EstimationLoop loop(output.params, recorder.callback());
  loop.addImu(resting(40.0));
  loop.addFrame(emptyFrame(40.05), nsOf(40.05));
  loop.restart();
  EXPECT_EQ(loop.inputResets(), 1u);
  loop.addImu(resting(40.1));
  EXPECT_TRUE(recorder.frames.empty()) << "the frame before the restart was dropped";
}

TEST(EstimationLoop, NothingIsWrittenBeforeInitialization) {
  const TempOutput output("csv");
  const EstimatorParams& params = output.params;
  {
    std::ofstream stale(params.result_csv);
    stale << "stale\n";
  }
  {
    EstimationLoop loop(params);
    for (int k = 0; k <= 100; ++k) loop.addImu(resting(50.0 + 0.005 * k));
    for (int f = 1; f < 5; ++f) loop.addFrame(emptyFrame(50.0 + 0.1 * f), nsOf(50.0 + 0.1 * f));
    EXPECT_EQ(loop.framesProcessed(), 4u);
    EXPECT_FALSE(loop.estimator().initialized());
    EXPECT_EQ(loop.posesWritten(), 0u);
  }
  EXPECT_EQ(std::filesystem::file_size(params.result_csv), 0u) << "truncated, nothing written";
}

}  // namespace
}  // namespace vins_estimator
