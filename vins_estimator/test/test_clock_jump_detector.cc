#include "vins_estimator/clock_jump_detector.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <limits>

namespace vins_estimator {
namespace {

using Stream = ClockJumpDetector::Stream;
using Verdict = ClockJumpDetector::Verdict;

TEST(ClockJumpDetector, ConfirmsAJumpBothStreamsShare) {
  ClockJumpDetector detector;
  for (int k = 0; k < 100; ++k) {
    EXPECT_EQ(detector.observe(Stream::kImu, k * 0.005, k * 0.005 + 0.001), Verdict::kPass);
    if (k % 10 == 0) {
      EXPECT_EQ(detector.observe(Stream::kCamera, k * 0.005, k * 0.005 + 0.02), Verdict::kPass);
    }
  }
  // IMU first: held until the camera follows.
  EXPECT_EQ(detector.observe(Stream::kImu, 0.5 + 10.0, 0.501), Verdict::kHold);
  EXPECT_EQ(detector.observe(Stream::kImu, 0.505 + 10.0, 0.506), Verdict::kHold);
  // A camera message from before the jump arrives late: still normal.
  EXPECT_EQ(detector.observe(Stream::kCamera, 0.49, 0.507), Verdict::kPass);
  EXPECT_EQ(detector.observe(Stream::kCamera, 0.54 + 10.0, 0.56), Verdict::kConfirmed);
  std::printf("  figure: jump measured = %.9f s (true 10)\n", detector.lastJump());
  EXPECT_NEAR(detector.shift(), 10.0, 1e-9);
  EXPECT_EQ(detector.jumps(), 1u);
  EXPECT_EQ(detector.observe(Stream::kImu, 0.51 + 10.0, 0.511), Verdict::kPass);
}

TEST(ClockJumpDetector, RejectsAJumpOfOneStream) {
  ClockJumpDetector detector;
  for (int k = 0; k < 100; ++k) detector.observe(Stream::kImu, k * 0.005, k * 0.005);
  detector.observe(Stream::kCamera, 0.45, 0.46);
  EXPECT_EQ(detector.observe(Stream::kImu, 3.5, 0.5), Verdict::kHold);
  // The camera goes on unchanged past the confirmation window.
  EXPECT_EQ(detector.observe(Stream::kCamera, 0.95, 0.96), Verdict::kPass);
  const double late = 0.5 + ClockJumpDetector::kConfirmWindow + 0.1;
  EXPECT_EQ(detector.observe(Stream::kCamera, late, late + 0.01), Verdict::kRejected);
  EXPECT_EQ(detector.shift(), 0.0);
  EXPECT_FALSE(detector.holding());
}

TEST(ClockJumpDetector, NeedsArrivalTimes) {
  ClockJumpDetector detector;
  const double unknown = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(detector.observe(Stream::kImu, 0.0, unknown), Verdict::kPass);
  EXPECT_EQ(detector.observe(Stream::kImu, 100.0, unknown), Verdict::kPass);
  EXPECT_EQ(detector.shift(), 0.0);
}

// Replaying faster than real time moves the offset steadily, never by a jump; pausing a replay
// moves it backwards. Neither is a clock jump.
TEST(ClockJumpDetector, IgnoresReplayRateAndPauses) {
  ClockJumpDetector detector;
  double arrival = 0.0;
  for (int k = 0; k < 2000; ++k) {
    arrival += k == 1000 ? 5.0 : 0.0005;  // 10x replay, and a 5 s pause
    ASSERT_EQ(detector.observe(Stream::kImu, k * 0.005, arrival), Verdict::kPass) << k;
    if (k % 10 == 0) {
      ASSERT_EQ(detector.observe(Stream::kCamera, k * 0.005, arrival), Verdict::kPass) << k;
    }
  }
  EXPECT_EQ(detector.jumps(), 0u);
}

}  // namespace
}  // namespace vins_estimator
