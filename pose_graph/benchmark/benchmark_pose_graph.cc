// Cost of one 4-DOF pose-graph optimization: simulated laps of 120 keyframes (0.26 m apart, a
// loop every second keyframe of the later laps), solved from the drifting VIO as after a first
// loop, and again warm-started after one more loop (what the node does on each new loop). CPU
// time of the one thread (Ceres single-threaded), so other jobs' load hardly changes it.
//   pose_graph_benchmark_pose_graph [laps]
#include <ctime>
#include <cstdio>
#include <cstdlib>

#include "drifting_trajectory.h"
#include "pose_graph/pose_graph.h"

namespace {

double cpuSeconds() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec + t.tv_nsec * 1e-9;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace pose_graph;
  const int laps = argc > 1 ? std::max(2, std::atoi(argv[1])) : 9;
  testing::TrajectorySettings settings;
  settings.laps = laps;
  const testing::DriftingTrajectory t = testing::makeDriftingTrajectory(settings);
  const int n = settings.keyframes_per_lap;
  PoseGraph graph;
  testing::addVioKeyframes(t, &graph);
  const int last = static_cast<int>(t.truth.size()) - 1;
  int loops = 0;
  for (int k = n; k < last; k += 2, ++loops) graph.addLoop(testing::trueLoop(t, k, k % n));

  double start = cpuSeconds();
  const OptimizationReport cold = graph.optimize();
  const double cold_ms = (cpuSeconds() - start) * 1e3;
  graph.addLoop(testing::trueLoop(t, last, last % n));
  start = cpuSeconds();
  const OptimizationReport warm = graph.optimize();
  const double warm_ms = (cpuSeconds() - start) * 1e3;

  std::printf("  %zu keyframes, %d loops; RMSE %.3f m (VIO) -> %.3f m\n", t.truth.size(),
              loops + 1, testing::positionRmse(t.truth, graph.keyframes(), true),
              testing::positionRmse(t.truth, graph.keyframes()));
  std::printf("  figure: optimize %d keyframes from VIO = %.1f ms (%d iterations)\n",
              cold.keyframes, cold_ms, cold.iterations);
  std::printf("  figure: optimize %d keyframes warm = %.1f ms (%d iterations)\n", warm.keyframes,
              warm_ms, warm.iterations);
  return 0;
}
