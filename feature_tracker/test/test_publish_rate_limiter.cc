// PublishRateLimiter: every frame at freq 0, the requested rate otherwise, with the reference
// window restarting once the achieved rate matches.
#include "feature_tracker/publish_rate_limiter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

namespace feature_tracker {
namespace {

// Publishing decisions for a camera stream at camera_hz for `seconds`, with optional jitter (s).
std::vector<bool> decide(double freq, double camera_hz, double seconds, double jitter = 0.0) {
  PublishRateLimiter limiter(freq);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> noise(-jitter, jitter);
  std::vector<bool> published;
  const int frames = static_cast<int>(seconds * camera_hz);
  limiter.reset(0.0);  // the first frame
  published.push_back(true);
  for (int k = 1; k < frames; ++k) {
    published.push_back(limiter.shouldPublish(k / camera_hz + noise(rng)));
  }
  return published;
}

double achievedRate(const std::vector<bool>& published, double camera_hz) {
  int count = 0;
  for (bool p : published) count += p ? 1 : 0;
  return count / (published.size() / camera_hz);
}

TEST(PublishRateLimiter, ZeroFrequencyPublishesEveryFrame) {
  const std::vector<bool> published = decide(0.0, 20.0, 10.0);
  const double rate = achievedRate(published, 20.0);
  std::printf("  figure: rate at freq 0 on a 20 Hz stream = %.3f Hz (threshold 20)\n", rate);
  for (bool p : published) EXPECT_TRUE(p);
}

TEST(PublishRateLimiter, HalvesA20HzStreamExactly) {
  const std::vector<bool> published = decide(10.0, 20.0, 20.0);
  // Frame 0 published, then every second frame.
  for (size_t k = 0; k < published.size(); ++k) EXPECT_EQ(published[k], k % 2 == 0) << k;
  const double rate = achievedRate(published, 20.0);
  std::printf("  figure: rate at freq 10 on a 20 Hz stream = %.3f Hz (threshold 10 +- 0.1)\n",
              rate);
  EXPECT_NEAR(rate, 10.0, 0.1);
}

TEST(PublishRateLimiter, HoldsTheRateOnOtherStreams) {
  struct Case {
    double freq, camera_hz, jitter, tolerance;
  };
  // Without a matching divisor the scheme settles near freq (round() allows up to freq + 0.5).
  const std::vector<Case> cases = {
      {10.0, 30.0, 0.0, 0.1}, {10.0, 20.0, 0.004, 0.5}, {15.0, 20.0, 0.0, 0.75},
      {7.0, 20.0, 0.0, 0.7},  {25.0, 100.0, 0.002, 0.5}};
  for (const Case& c : cases) {
    const double rate = achievedRate(decide(c.freq, c.camera_hz, 60.0, c.jitter), c.camera_hz);
    std::printf("  figure: rate at freq %.0f on a %.0f Hz stream (jitter %.3f s) = %.3f Hz "
                "(threshold %.1f +- %.2f)\n",
                c.freq, c.camera_hz, c.jitter, rate, c.freq, c.tolerance);
    EXPECT_NEAR(rate, c.freq, c.tolerance);
  }
}

TEST(PublishRateLimiter, FasterThanTheCameraPublishesEverything) {
  const double rate = achievedRate(decide(50.0, 20.0, 10.0), 20.0);
  std::printf("  figure: rate at freq 50 on a 20 Hz stream = %.3f Hz (threshold 20)\n", rate);
  EXPECT_DOUBLE_EQ(rate, 20.0);
}

TEST(PublishRateLimiter, NoReferenceMeansPublishAndStart) {
  PublishRateLimiter limiter(10.0);
  EXPECT_FALSE(limiter.hasReference());
  EXPECT_TRUE(limiter.shouldPublish(5.0));
  EXPECT_TRUE(limiter.hasReference());
  EXPECT_FALSE(limiter.shouldPublish(5.0));   // no time elapsed
  EXPECT_FALSE(limiter.shouldPublish(5.05));  // 20 Hz would be too fast
  EXPECT_TRUE(limiter.shouldPublish(5.1));
}

TEST(PublishRateLimiter, RejectsBadFrequencies) {
  EXPECT_THROW(PublishRateLimiter{-1.0}, std::invalid_argument);
  EXPECT_THROW(PublishRateLimiter{std::nan("")}, std::invalid_argument);
  EXPECT_THROW(PublishRateLimiter{std::numeric_limits<double>::infinity()},
               std::invalid_argument);
}

}  // namespace
}  // namespace feature_tracker
