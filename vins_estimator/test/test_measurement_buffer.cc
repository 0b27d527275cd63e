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
  ImuSample nan_sample = sampleAt(1.005);
  nan_sample.acc.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(buffer.addImu(nan_sample), InputStatus::kDroppedNonFinite);
  EXPECT_EQ(buffer.addImu(sampleAt(1.005)), InputStatus::kAccepted);
  EXPECT_EQ(buffer.addImu(sampleAt(1.7)), InputStatus::kAcceptedAfterGap);
  EXPECT_EQ(buffer.pendingImu(), 3u);
}

TEST(MeasurementBuffer, RejectsBadFrames) {
  MeasurementBuffer buffer;
  EXPECT_EQ(buffer.addFrame(frameAt(0.5)), InputStatus::kDroppedBeforeImu);
  buffer.addImu(sampleAt(0.4));
  EXPECT_EQ(buffer.addFrame(frameAt(0.5)), InputStatus::kAccepted);
  EXPECT_EQ(buffer.addFrame(frameAt(0.5)), InputStatus::kDroppedDuplicate);
  EXPECT_EQ(buffer.addFrame(frameAt(0.45)), InputStatus::kDroppedOutOfOrder);
  FeatureFrame bad = frameAt(0.6);
  bad.points[0].normalized.x() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(buffer.addFrame(bad), InputStatus::kDroppedNonFinite);
  EXPECT_EQ(buffer.pendingFrames(), 1u);
}

TEST(MeasurementBuffer, DropsFramesBeforeImuCoverage) {
  MeasurementBuffer buffer;
  buffer.addImu(sampleAt(1.0));
  buffer.addFrame(frameAt(1.0));  // at the first IMU sample: no interval to integrate
  buffer.addFrame(frameAt(1.02));
  for (int i = 1; i <= 10; ++i) buffer.addImu(sampleAt(1.0 + i * 0.005));
  auto m = buffer.pop(0.0);
  ASSERT_TRUE(m.has_value());
  EXPECT_DOUBLE_EQ(m->frame.timestamp, 1.02);
}

}  // namespace
}  // namespace vins_estimator
