// Offline-run statistics: percentiles and timing summaries.
#include <gtest/gtest.h>

#include <cstdio>
#include <vector>

#include "vins_estimator/offline/run_statistics.h"

namespace vins_estimator {
namespace offline {
namespace {

TEST(RunStatistics, PercentilesInterpolateBetweenRanks) {
  const std::vector<double> samples = {5.0, 1.0, 4.0, 2.0, 3.0};  // unsorted on purpose
  EXPECT_DOUBLE_EQ(percentile(samples, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(percentile(samples, 0.5), 3.0);
  EXPECT_DOUBLE_EQ(percentile(samples, 1.0), 5.0);
  EXPECT_DOUBLE_EQ(percentile(samples, 0.95), 4.8);
  EXPECT_DOUBLE_EQ(percentile({2.0, 4.0}, 0.5), 3.0);
  EXPECT_DOUBLE_EQ(percentile({7.0}, 0.95), 7.0);
  EXPECT_DOUBLE_EQ(percentile({}, 0.5), 0.0);
  EXPECT_DOUBLE_EQ(percentile(samples, 2.0), 5.0) << "fractions are clamped";
}

TEST(RunStatistics, SummaryOfTimes) {
  std::vector<double> ms;
  for (int i = 1; i <= 100; ++i) ms.push_back(i);
  const TimingStats s = summarizeTimes(ms);
  std::printf("  figure: p95 of 1..100 ms = %.2f ms (threshold 95.05)\n", s.p95_ms);
  EXPECT_EQ(s.count, 100u);
  EXPECT_DOUBLE_EQ(s.mean_ms, 50.5);
  EXPECT_DOUBLE_EQ(s.median_ms, 50.5);
  EXPECT_DOUBLE_EQ(s.p95_ms, 95.05);
  EXPECT_DOUBLE_EQ(s.max_ms, 100.0);
  EXPECT_EQ(summarizeTimes({}).count, 0u);
}

TEST(RunStatistics, RealTimeFactor) {
  RunSummary s;
  s.bag_duration_s = 20.0;
  s.wall_s = 8.0;
  EXPECT_DOUBLE_EQ(s.realTimeFactor(), 2.5);
  s.wall_s = 0.0;
  EXPECT_DOUBLE_EQ(s.realTimeFactor(), 0.0);
}

}  // namespace
}  // namespace offline
}  // namespace vins_estimator
