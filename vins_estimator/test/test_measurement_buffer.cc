#include "vins_estimator/measurement_buffer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

namespace vins_estimator {
namespace {

ImuSample sampleAt(double t) {
  ImuSample s;
  s.t = t;
  // A linear signal: interpolation must reproduce it exactly.
  s.acc = Eigen::Vector3d(t, 2.0 * t, 9.81);
  s.gyr = Eigen::Vector3d(-t, 0.5, 3.0 * t);
  return s;
}

FeatureFrame frameAt(double t) {
  FeatureFrame f;
  f.timestamp = t;
  FeaturePoint p;
  p.id = 1;
  f.points.push_back(p);
  return f;
}

TEST(MeasurementBuffer, PairsFramesWithInterpolatedImu) {
  MeasurementBuffer buffer;
  for (int i = 0; i <= 100; ++i) ASSERT_EQ(buffer.addImu(sampleAt(i * 0.005)), InputStatus::kAccepted);
  ASSERT_EQ(buffer.addFrame(frameAt(0.1012)), InputStatus::kAccepted);
  ASSERT_EQ(buffer.addFrame(frameAt(0.2013)), InputStatus::kAccepted);
  const double td = 0.003;

  auto first = buffer.pop(td);
  ASSERT_TRUE(first.has_value());
  EXPECT_DOUBLE_EQ(first->imu.front().t, 0.0);
  EXPECT_DOUBLE_EQ(first->imu.back().t, 0.1012 + td);
  const ImuSample expected = sampleAt(0.1012 + td);
  const double interp_error = (first->imu.back().acc - expected.acc).norm() +
                              (first->imu.back().gyr - expected.gyr).norm();
  std::printf("  figure: interpolation error at frame time = %.2e (threshold 1e-12)\n",
              interp_error);
  EXPECT_LT(interp_error, 1e-12);

  auto second = buffer.pop(td);
  ASSERT_TRUE(second.has_value());
  // The next interval starts exactly where the previous one ended.
  EXPECT_DOUBLE_EQ(second->imu.front().t, first->imu.back().t);
  EXPECT_DOUBLE_EQ(second->imu.back().t, 0.2013 + td);
  for (size_t i = 1; i < second->imu.size(); ++i) {
    EXPECT_GT(second->imu[i].t, second->imu[i - 1].t) << "time must strictly increase";
  }
  EXPECT_FALSE(buffer.pop(td).has_value());
}

TEST(MeasurementBuffer, WaitsForImuCoverage) {
  MeasurementBuffer buffer;
  for (int i = 0; i <= 10; ++i) buffer.addImu(sampleAt(i * 0.005));
  buffer.addFrame(frameAt(0.06));
  EXPECT_FALSE(buffer.pop(0.0).has_value()) << "IMU ends at 0.05 < 0.06";
  buffer.addImu(sampleAt(0.065));
  buffer.addImu(sampleAt(0.07));
  EXPECT_FALSE(buffer.pop(0.0).has_value()) << "0.065 waits for its spike check";
  buffer.addImu(sampleAt(0.075));
  EXPECT_TRUE(buffer.pop(0.0).has_value());
}

TEST(MeasurementBuffer, FrameAtSampleTimeGivesNoZeroLengthSteps) {
  MeasurementBuffer buffer;
  for (int i = 0; i <= 40; ++i) buffer.addImu(sampleAt(i * 0.005));
  buffer.addFrame(frameAt(0.05));
  buffer.addFrame(frameAt(0.1));
  auto a = buffer.pop(0.0);
  auto b = buffer.pop(0.0);
  ASSERT_TRUE(a && b);
  for (const auto* m : {&*a, &*b}) {
    for (size_t i = 1; i < m->imu.size(); ++i) EXPECT_GT(m->imu[i].t, m->imu[i - 1].t);
  }
  EXPECT_EQ(b->imu.size(), 11u);  // 0.05, 0.055, ..., 0.1
}

TEST(MeasurementBuffer, RejectsBadImu) {
  MeasurementBuffer buffer;
  EXPECT_EQ(buffer.addImu(sampleAt(1.0)), InputStatus::kAccepted);
  EXPECT_EQ(buffer.addImu(sampleAt(1.0)), InputStatus::kDroppedDuplicate);
  EXPECT_EQ(buffer.addImu(sampleAt(0.9)), InputStatus::kDroppedOutOfOrder);
  EXPECT_EQ(buffer.addImu(sampleAt(1.0 - 1.5)), InputStatus::kAcceptedNewStream);
  for (int k = 1; k <= 3; ++k) EXPECT_EQ(buffer.addImu(sampleAt(1.0 + 0.005 * k)), InputStatus::kAccepted);
  EXPECT_NEAR(buffer.nominalImuPeriod(), 0.005, 1e-12);
  ImuSample nan_sample = sampleAt(1.02);
  nan_sample.acc.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(buffer.addImu(nan_sample), InputStatus::kDroppedNonFinite);
  ImuSample saturated = sampleAt(1.02);
  saturated.acc.y() = 1.5 * buffer.limits().acc_range;
  EXPECT_EQ(buffer.addImu(saturated), InputStatus::kDroppedOutOfRange);
  saturated = sampleAt(1.02);
  saturated.gyr.z() = -1.5 * buffer.limits().gyr_range;
  EXPECT_EQ(buffer.addImu(saturated), InputStatus::kDroppedOutOfRange);
  EXPECT_EQ(buffer.addImu(sampleAt(1.02)), InputStatus::kAccepted);
  EXPECT_EQ(buffer.addImu(sampleAt(1.7)), InputStatus::kAcceptedBridged);
  ImuSample late = sampleAt(1.0);  // small values: within the range
  late.t = 1.7 + buffer.limits().max_bridged_gap + 0.1;
  EXPECT_EQ(buffer.addImu(late), InputStatus::kAcceptedAfterGap);
}

// Isolated wrong samples inside the sensor's range are found against their neighbours and
// dropped; the hole is bridged by interpolation. A real step of the signal is kept.
TEST(MeasurementBuffer, DropsSpikesAndKeepsSteps) {
  MeasurementBuffer buffer;
  const double dt = 0.005;
  std::vector<double> spike_times;
  for (int i = 0; i < 200; ++i) {
    ImuSample s = sampleAt(i * dt);
    if (i >= 150) s.acc.x() += 40.0;  // an impact: the signal steps and stays
    if (i == 40 || i == 90 || i == 91) {  // a single spike and a two-sample burst
      s.acc.z() += (i == 90 ? -1.0 : 1.0) * 2.0 * MeasurementBuffer::kSpikeAcc;
      spike_times.push_back(s.t);
    }
    if (i == 120) {
      s.gyr.y() += 2.0 * MeasurementBuffer::kSpikeGyr;
      spike_times.push_back(s.t);
    }
    ASSERT_EQ(buffer.addImu(s), InputStatus::kAccepted) << i;
  }
  buffer.addFrame(frameAt(0.9));
  buffer.addFrame(frameAt(0.98));
  std::vector<ImuSample> released;
  while (auto m = buffer.pop(0.0)) released.insert(released.end(), m->imu.begin(), m->imu.end());
  std::printf("  figure: spikes dropped = %zu (threshold %zu)\n", buffer.spikesDropped(),
              spike_times.size());
  EXPECT_EQ(buffer.spikesDropped(), spike_times.size());
  size_t bridged = 0, steps_kept = 0;
  for (const ImuSample& s : released) {
    for (double t : spike_times) EXPECT_NE(s.t, t) << "a spike was passed on";
    if (s.bridged_gap > 0.0) ++bridged;
    if (s.t >= 150 * dt - 1e-9 && s.acc.x() > s.t + 39.0) ++steps_kept;
  }
  // A single dropped sample leaves a 2-period step (interpolated, too short to flag); the
  // two-sample burst a 3-period one, flagged as bridged.
  EXPECT_EQ(bridged, 1u);
  EXPECT_GT(steps_kept, 20u) << "the real step was taken for spikes";
}

// The interval across a gap is flagged with the gap's length, on both sides of a frame inside it.
TEST(MeasurementBuffer, FlagsBridgedIntervals) {
  MeasurementBuffer buffer;
  for (int i = 0; i <= 20; ++i) buffer.addImu(sampleAt(i * 0.005));
  EXPECT_EQ(buffer.addImu(sampleAt(0.4)), InputStatus::kAcceptedBridged);
  for (int i = 1; i <= 4; ++i) buffer.addImu(sampleAt(0.4 + i * 0.005));
  buffer.addFrame(frameAt(0.05));
  buffer.addFrame(frameAt(0.25));  // inside the gap 0.1 -> 0.4
  buffer.addFrame(frameAt(0.41));
  std::vector<SynchronizedMeasurement> out;
  while (auto m = buffer.pop(0.0)) out.push_back(*m);
  ASSERT_EQ(out.size(), 3u);
  for (const ImuSample& s : out[0].imu) EXPECT_EQ(s.bridged_gap, 0.0);
  ASSERT_GE(out[1].imu.size(), 2u);
  EXPECT_NEAR(out[1].imu.back().bridged_gap, 0.3, 1e-9) << "the frame inside the gap";
  EXPECT_NEAR(out[2].imu[1].bridged_gap, 0.3, 1e-9) << "the rest of the gap";
  EXPECT_EQ(out[2].imu.back().bridged_gap, 0.0);
  // Linear signal: the interpolation inside the gap is exact.
  EXPECT_NEAR(out[1].imu.back().acc.x(), 0.25, 1e-12);
}

TEST(MeasurementBuffer, RejectsBadFrames) {
  MeasurementBuffer buffer;
  EXPECT_EQ(buffer.addFrame(frameAt(0.3)), InputStatus::kAccepted);  // waits for the IMU
  EXPECT_EQ(buffer.addFrame(frameAt(0.35)), InputStatus::kDroppedBeforeImu);
  buffer.addImu(sampleAt(0.4));
  EXPECT_EQ(buffer.addFrame(frameAt(0.5)), InputStatus::kAccepted);
  EXPECT_EQ(buffer.addFrame(frameAt(0.5)), InputStatus::kDroppedDuplicate);
  EXPECT_EQ(buffer.addFrame(frameAt(0.45)), InputStatus::kDroppedOutOfOrder);
  FeatureFrame bad = frameAt(0.6);
  bad.points[0].normalized.x() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(buffer.addFrame(bad), InputStatus::kDroppedNonFinite);
  EXPECT_EQ(buffer.pendingFrames(), 2u);  // 0.3 (before the IMU: pop() drops it) and 0.5
}

TEST(MeasurementBuffer, DropsFramesBeforeImuCoverage) {
  MeasurementBuffer buffer;
  buffer.addFrame(frameAt(0.98));  // waits for the IMU, which then starts after it
  buffer.addImu(sampleAt(1.0));
  buffer.addFrame(frameAt(1.02));
  for (int i = 1; i <= 10; ++i) buffer.addImu(sampleAt(1.0 + i * 0.005));
  auto m = buffer.pop(0.0);
  ASSERT_TRUE(m.has_value());
  EXPECT_DOUBLE_EQ(m->frame.timestamp, 1.02);
  EXPECT_FALSE(buffer.pop(0.0).has_value());
}

// Camera and IMU starting on the same stamp (as EuRoC's do), the frame arriving first: the
// frame is the window's first, with the one sample at its time; the next frame's interval
// starts there.
TEST(MeasurementBuffer, FirstFrameOnTheFirstImuStampStartsTheWindow) {
  MeasurementBuffer buffer;
  EXPECT_EQ(buffer.addFrame(frameAt(1.0)), InputStatus::kAccepted);
  buffer.addImu(sampleAt(1.0));
  EXPECT_EQ(buffer.addFrame(frameAt(1.02)), InputStatus::kAccepted);
  for (int i = 1; i <= 10; ++i) buffer.addImu(sampleAt(1.0 + i * 0.005));
  auto first = buffer.pop(0.0);
  ASSERT_TRUE(first.has_value());
  EXPECT_DOUBLE_EQ(first->frame.timestamp, 1.0);
  ASSERT_EQ(first->imu.size(), 1u);
  EXPECT_DOUBLE_EQ(first->imu[0].t, 1.0);
  auto second = buffer.pop(0.0);
  ASSERT_TRUE(second.has_value());
  EXPECT_DOUBLE_EQ(second->frame.timestamp, 1.02);
  ASSERT_GE(second->imu.size(), 2u);
  EXPECT_DOUBLE_EQ(second->imu.front().t, 1.0);
  EXPECT_DOUBLE_EQ(second->imu.back().t, 1.02);
  for (size_t k = 1; k < second->imu.size(); ++k) {
    EXPECT_GT(second->imu[k].t, second->imu[k - 1].t);
  }
}

}  // namespace
}  // namespace vins_estimator
