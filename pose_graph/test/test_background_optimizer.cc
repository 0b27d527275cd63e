// The optimization thread: same result as the synchronous solve, keyframes keep arriving while
// it runs, and newer keyframes follow the drift correction.
#include "pose_graph/background_optimizer.h"

#include <gtest/gtest.h>

#include <atomic>

#include "drifting_trajectory.h"

namespace pose_graph {
namespace {

TEST(BackgroundOptimizer, MatchesSynchronousSolveWhileKeyframesArrive) {
  testing::TrajectorySettings settings;
  settings.laps = 3;
  const testing::DriftingTrajectory t = testing::makeDriftingTrajectory(settings);
  const int n = settings.keyframes_per_lap;

  PoseGraph reference;
  for (int k = 0; k < 2 * n; ++k) reference.addKeyframe(k, t.vio[k].p, t.vio[k].q);
  for (int k = n; k < 2 * n; k += 5) ASSERT_TRUE(reference.addLoop(testing::trueLoop(t, k, k - n)));
  ASSERT_TRUE(reference.optimize().ran);

  PoseGraph graph;
  std::atomic<int> solves{0};
  {
    BackgroundOptimizer optimizer(&graph, [&](const OptimizationReport&) { ++solves; });
    for (int k = 0; k < 2 * n; ++k) graph.addKeyframe(k, t.vio[k].p, t.vio[k].q);
    for (int k = n; k < 2 * n; k += 5) ASSERT_TRUE(graph.addLoop(testing::trueLoop(t, k, k - n)));
    optimizer.requestOptimization();
    // The third lap arrives while the solve may be running.
    for (int k = 2 * n; k < 3 * n; ++k) graph.addKeyframe(k, t.vio[k].p, t.vio[k].q);
    optimizer.waitUntilIdle();
  }
  EXPECT_GE(solves.load(), 1);
  for (int k = 0; k < 2 * n; ++k) {
    EXPECT_LT((graph.keyframe(k).p - reference.keyframe(k).p).norm(), 1e-9) << k;
  }
  const YawShift drift = reference.drift();
  for (int k = 2 * n; k < 3 * n; ++k) {
    EXPECT_LT((graph.keyframe(k).p - drift.apply(t.vio[k].p)).norm(), 1e-9) << k;
  }
}

TEST(BackgroundOptimizer, StopsCleanlyWithoutWork) {
  PoseGraph graph;
  int solves = 0;
  {
    BackgroundOptimizer optimizer(&graph, [&](const OptimizationReport&) { ++solves; });
    optimizer.requestOptimization();  // nothing to optimize: no callback
    optimizer.waitUntilIdle();
  }
  EXPECT_EQ(solves, 0);
}

}  // namespace
}  // namespace pose_graph
