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

#include "vins_estimator/output/estimation_loop.h"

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
  EXPECT_EQ(loop.addFrame(emptyFrame(29.0), nsOf(29.0)).status, InputStatus::kDroppedBeforeImu);
  EXPECT_EQ(loop.addImu(resting(30.0)).status, InputStatus::kAccepted);
  EXPECT_EQ(loop.addImu(resting(30.005)).status, InputStatus::kAccepted);

  InputOutcome o = loop.addImu(resting(30.005));
  EXPECT_EQ(o.status, InputStatus::kDroppedDuplicate);
  EXPECT_FALSE(o.estimator_reset);
  o = loop.addImu(resting(30.001));
  EXPECT_EQ(o.status, InputStatus::kDroppedOutOfOrder);
  EXPECT_FALSE(o.estimator_reset);
  EXPECT_EQ(loop.inputResets(), 0u);

  ImuSample nan_sample = resting(30.01);
  nan_sample.gyr.y() = std::numeric_limits<double>::quiet_NaN();
  o = loop.addImu(nan_sample);
  EXPECT_EQ(o.status, InputStatus::kDroppedNonFinite);
  EXPECT_TRUE(o.estimator_reset);
  EXPECT_EQ(loop.inputResets(), 1u);

  // After the reset the stream starts again; a frame inside a 1 s gap is never processed.
  loop.addImu(resting(30.015));
  loop.addFrame(emptyFrame(30.5), nsOf(30.5));
  o = loop.addImu(resting(31.015));
  EXPECT_EQ(o.status, InputStatus::kAcceptedAfterGap);
  EXPECT_TRUE(o.estimator_reset);
  EXPECT_EQ(loop.inputResets(), 2u);
  EXPECT_TRUE(recorder.frames.empty()) << "the frame in the gap cannot be integrated";

  // The sample after the gap started the new stream: the next frame is processed normally.
  loop.addFrame(emptyFrame(31.02), nsOf(31.02));
  for (int k = 1; k <= 3; ++k) loop.addImu(resting(31.015 + 0.005 * k));
  ASSERT_EQ(recorder.frames.size(), 1u);
  EXPECT_EQ(recorder.frames[0].stamp_ns, nsOf(31.02));
  std::printf("  figure: input resets after a NaN and a 1 s gap = %zu (threshold 2)\n",
              loop.inputResets());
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
