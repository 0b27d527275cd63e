// The 4-DOF pose graph on simulated drifting trajectories with loop constraints.
#include "pose_graph/pose_graph.h"

#include <gtest/gtest.h>

#include <cstdio>

#include "drifting_trajectory.h"

namespace pose_graph {
namespace {

using testing::DriftingTrajectory;
using testing::TrajectorySettings;

double degrees(double rad) { return rad * 180.0 / M_PI; }

// Loops from every `stride`-th keyframe of the later laps to the same place on the first lap.
int addLapLoops(const DriftingTrajectory& t, int stride, PoseGraph* graph) {
  int added = 0;
  for (size_t k = t.keyframes_per_lap; k < t.truth.size(); k += stride) {
    const int old = static_cast<int>(k % t.keyframes_per_lap);
    std::string why;
    EXPECT_TRUE(graph->addLoop(testing::trueLoop(t, static_cast<int>(k), old), &why)) << why;
    ++added;
  }
  return added;
}

// Largest disagreement between the corrected poses and the loops they should satisfy.
void loopInconsistency(const PoseGraph& graph, double* max_position, double* max_yaw) {
  *max_position = 0.0;
  *max_yaw = 0.0;
  for (const GraphKeyframe& kf : graph.keyframes()) {
    if (!kf.has_loop) continue;
    const GraphKeyframe old = graph.keyframe(kf.loop.old_index);
    const Eigen::Vector3d relative_t = old.q.conjugate() * (kf.p - old.p);
    const double relative_yaw = wrapAngle(yawOf(kf.q) - yawOf(old.q));
    *max_position = std::max(*max_position, (relative_t - kf.loop.relative_t).norm());
    *max_yaw = std::max(*max_yaw, std::abs(wrapAngle(relative_yaw - kf.loop.relative_yaw)));
  }
}

// The first `n` keyframes at their true poses, as a saved first session (the base map).
std::vector<GraphKeyframe> firstLapAsMap(const DriftingTrajectory& t, int n) {
  PoseGraph first_session;
  for (int k = 0; k < n; ++k) first_session.addKeyframe(k, t.truth[k].p, t.truth[k].q);
  return first_session.keyframes();
}

TEST(PoseGraph, SequentialOnlyGraphKeepsVioPoses) {
  const DriftingTrajectory t = testing::makeDriftingTrajectory(TrajectorySettings());
  PoseGraph graph;
  testing::addVioKeyframes(t, &graph);
  EXPECT_FALSE(graph.optimizationPending());
  EXPECT_FALSE(graph.optimize().ran);
  for (const GraphKeyframe& kf : graph.keyframes()) {
    EXPECT_EQ((kf.p - kf.p_vio).norm(), 0.0);
    EXPECT_LT(kf.q.angularDistance(kf.q_vio), 1e-12);
  }
}

TEST(PoseGraph, LoopAgreeingWithVioChangesNothing) {
  const DriftingTrajectory t = testing::makeDriftingTrajectory(TrajectorySettings());
  PoseGraph graph;
  testing::addVioKeyframes(t, &graph);
  // The loop measured on the VIO poses themselves: every residual is zero at the VIO solution.
  DriftingTrajectory vio_as_truth = t;
  vio_as_truth.truth = t.vio;
  ASSERT_TRUE(graph.addLoop(testing::trueLoop(vio_as_truth, 200, 80)));
  const OptimizationReport report = graph.optimize();
  ASSERT_TRUE(report.ran);
  EXPECT_EQ(report.first_index, 80);
  EXPECT_EQ(report.current_index, 200);
  EXPECT_EQ(report.keyframes, 121);
  EXPECT_LT(report.final_cost, 1e-18);
  for (const GraphKeyframe& kf : graph.keyframes()) {
    EXPECT_LT((kf.p - kf.p_vio).norm(), 1e-9) << kf.index;
    EXPECT_LT(kf.q.angularDistance(kf.q_vio), 1e-9) << kf.index;
  }
  EXPECT_LT(std::abs(graph.drift().yaw), 1e-9);
  EXPECT_LT(graph.drift().t.norm(), 1e-9);
}

TEST(PoseGraph, TrueLoopsCorrectDrift) {
  const DriftingTrajectory t = testing::makeDriftingTrajectory(TrajectorySettings());
  PoseGraphOptions options;
  options.loop_edge_weight = 1.0;  // exact loops: the solve must close them (default 0.1)
  PoseGraph graph(options);
  testing::addVioKeyframes(t, &graph);
  const int loops = addLapLoops(t, 2, &graph);
  const OptimizationReport report = graph.optimize();
  ASSERT_TRUE(report.ran);
  EXPECT_EQ(report.loop_edges, loops);
  EXPECT_EQ(report.first_index, 0);
  const std::vector<GraphKeyframe> kfs = graph.keyframes();
  const double before = testing::positionRmse(t.truth, kfs, true);
  const double after = testing::positionRmse(t.truth, kfs);
  double loop_position = 0.0, loop_yaw = 0.0;
  loopInconsistency(graph, &loop_position, &loop_yaw);
  std::printf("  %d loops, %d iterations, %.1f ms: position RMSE %.3f m -> %.3f m; "
              "loops agree within %.2f mm / %.3f deg\n",
              loops, report.iterations, report.solve_seconds * 1e3, before, after,
              loop_position * 1e3, degrees(loop_yaw));
  EXPECT_GT(before, 0.1);  // the simulated drift is real
  EXPECT_LT(after, before / 3.0);
  EXPECT_LT(loop_position, 0.01);
  EXPECT_LT(degrees(loop_yaw), 0.1);
  // The circle's heading passes +-pi: some loops join keyframes on both sides of the wrap.
  int loops_across_wrap = 0;
  for (const GraphKeyframe& kf : kfs) {
    if (!kf.has_loop) continue;
    const double yaw_old = yawOf(kfs[kf.loop.old_index].q_vio), yaw_cur = yawOf(kf.q_vio);
    if (std::abs(yaw_old) > 3.0 && std::abs(yaw_cur) > 3.0 && yaw_old * yaw_cur < 0) {
      ++loops_across_wrap;
    }
  }
  EXPECT_GE(loops_across_wrap, 1);
  for (const GraphKeyframe& kf : kfs) {
    // Roll and pitch are the VIO's; yaw stays wrapped.
    const YawPitchRoll corrected = yawPitchRollOf(kf.q), vio = yawPitchRollOf(kf.q_vio);
    EXPECT_NEAR(corrected.pitch, vio.pitch, 1e-9);
    EXPECT_NEAR(corrected.roll, vio.roll, 1e-9);
    EXPECT_LE(std::abs(corrected.yaw), M_PI);
  }
}

TEST(PoseGraph, DriftCorrectionMovesLaterKeyframesAndOdometry) {
  TrajectorySettings settings;
  settings.laps = 3;
  const DriftingTrajectory t = testing::makeDriftingTrajectory(settings);
  const int loop_current = 2 * settings.keyframes_per_lap - 1;  // end of the second lap
  PoseGraph graph;
  for (int k = 0; k <= loop_current; ++k) {
    graph.addKeyframe(k, t.vio[k].p, t.vio[k].q);
  }
  for (size_t k = settings.keyframes_per_lap; k <= static_cast<size_t>(loop_current); k += 5) {
    const int current = static_cast<int>(k);
    ASSERT_TRUE(graph.addLoop(testing::trueLoop(t, current, current - settings.keyframes_per_lap)));
  }
  ASSERT_TRUE(graph.optimize().ran);
  const YawShift drift = graph.drift();
  const GraphKeyframe current = graph.keyframe(loop_current);
  // The drift maps the newest optimized keyframe's VIO pose onto its corrected pose.
  EXPECT_LT((drift.apply(current.p_vio) - current.p).norm(), 1e-9);
  EXPECT_LT(drift.apply(current.q_vio).angularDistance(current.q), 1e-9);
  // A keyframe after the loop and the odometry are corrected the same way.
  const int later = loop_current + 10;
  const int index = graph.addKeyframe(later, t.vio[later].p, t.vio[later].q);
  const GraphKeyframe kf = graph.keyframe(index);
  EXPECT_LT((kf.p - drift.apply(t.vio[later].p)).norm(), 1e-12);
  Eigen::Vector3d p;
  Eigen::Quaterniond q;
  graph.correct(t.vio[later].p, t.vio[later].q, &p, &q);
  EXPECT_LT((p - kf.p).norm(), 1e-12);
  EXPECT_LT(q.angularDistance(kf.q), 1e-12);
  // ... and much closer to the truth than the VIO is.
  const double vio_error = (t.vio[later].p - t.truth[later].p).norm();
  const double corrected_error = (kf.p - t.truth[later].p).norm();
  std::printf("  keyframe after the loop: VIO error %.3f m, corrected %.3f m\n", vio_error,
              corrected_error);
  EXPECT_LT(corrected_error, vio_error / 3.0);
}

TEST(PoseGraph, OutlierLoopIsDownWeighted) {
  const DriftingTrajectory t = testing::makeDriftingTrajectory(TrajectorySettings());
  auto solve = [&](double huber_delta, bool with_outlier) {
    PoseGraphOptions options;
    options.loop_huber_delta = huber_delta;
    options.max_loop_gap_base = 0.0;  // let the outlier in: this test is about its weight
    PoseGraph graph(options);
    testing::addVioKeyframes(t, &graph);
    addLapLoops(t, 5, &graph);
    if (with_outlier) {
      // A wrong match: 2 m and 20 deg off the true relative pose.
      LoopConstraint wrong = testing::trueLoop(t, 182, 62);
      wrong.relative_t += Eigen::Vector3d(1.6, -1.2, 0.0);
      wrong.relative_yaw = wrapAngle(wrong.relative_yaw + 20.0 * M_PI / 180.0);
      EXPECT_TRUE(graph.addLoop(wrong));
    }
    graph.optimize();
    return testing::positionRmse(t.truth, graph.keyframes());
  };
  const double clean = solve(0.1, false);
  const double robust = solve(0.1, true);
  const double plain = solve(0.0, true);
  std::printf("  position RMSE: no outlier %.3f m, outlier with Huber %.3f m, without %.3f m\n",
              clean, robust, plain);
  EXPECT_LT(robust, clean + 0.03);
  EXPECT_LT(robust, plain);
}

TEST(PoseGraph, RefusesImplausibleLoops) {
  const DriftingTrajectory t = testing::makeDriftingTrajectory(TrajectorySettings());
  PoseGraph graph;
  testing::addVioKeyframes(t, &graph);
  std::string why;
  LoopConstraint loop = testing::trueLoop(t, 150, 30);
  loop.relative_yaw = 40.0 * M_PI / 180.0;
  EXPECT_FALSE(graph.addLoop(loop, &why));
  EXPECT_NE(why.find("yaw"), std::string::npos) << why;
  loop = testing::trueLoop(t, 150, 30);
  loop.relative_t = Eigen::Vector3d(25.0, 0.0, 0.0);
  EXPECT_FALSE(graph.addLoop(loop, &why));
  loop = testing::trueLoop(t, 150, 30);
  loop.old_index = 150;
  EXPECT_FALSE(graph.addLoop(loop, &why));
  loop.current_index = 100000;
  EXPECT_FALSE(graph.addLoop(loop, &why));
  loop = testing::trueLoop(t, 150, 30);
  loop.relative_t.x() = std::nan("");
  EXPECT_FALSE(graph.addLoop(loop, &why));
  EXPECT_FALSE(graph.optimizationPending());
}

// A loop that passed the image checks but puts the current keyframe metres away from where the
// graph (VIO + earlier loops) has it, far beyond the drift since the old keyframe, is a place
// that looks the same elsewhere: refused. The true loop after one drifting lap is taken.
TEST(PoseGraph, RefusesLoopsBeyondTheDriftAllowance) {
  const DriftingTrajectory t = testing::makeDriftingTrajectory(TrajectorySettings());
  PoseGraph graph;
  testing::addVioKeyframes(t, &graph);
  std::string why;
  LoopConstraint aliased = testing::trueLoop(t, 182, 62);
  aliased.relative_t += Eigen::Vector3d(1.6, -1.2, 0.0);  // 2 m off
  EXPECT_FALSE(graph.addLoop(aliased, &why));
  EXPECT_NE(why.find("disagrees with the graph"), std::string::npos) << why;
  std::printf("  figure: 2 m off loop refused: %s\n", why.c_str());
  LoopConstraint turned = testing::trueLoop(t, 182, 62);
  turned.relative_yaw = wrapAngle(turned.relative_yaw + 25.0 * M_PI / 180.0);
  EXPECT_FALSE(graph.addLoop(turned, &why));
  std::printf("  figure: 25 deg off loop refused: %s\n", why.c_str());
  const LoopConstraint right = testing::trueLoop(t, 182, 62);
  const GraphKeyframe current = graph.keyframe(182), old = graph.keyframe(62);
  const double vio_gap = (old.p + old.q * right.relative_t - current.p).norm();
  EXPECT_TRUE(graph.addLoop(right, &why)) << why;
  std::printf("  figure: true loop after one lap taken, VIO gap %.3f m\n", vio_gap);
}

// A second session in its own VIO frame loops into the saved first session (the base map).
TEST(PoseGraph, NewSessionIsMergedIntoBaseMap) {
  TrajectorySettings settings;
  const DriftingTrajectory t = testing::makeDriftingTrajectory(settings);
  const int n = settings.keyframes_per_lap;
  PoseGraph graph;
  graph.loadBaseMap(firstLapAsMap(t, n));
  EXPECT_EQ(graph.currentSequence(), 1);
  // The second lap's VIO, seen in a frame rotated by 1 rad and moved by (3, -2, 0.5).
  YawShift session_frame;
  session_frame.yaw = 1.0;
  session_frame.t = Eigen::Vector3d(3.0, -2.0, 0.5);
  const YawShift to_session{-1.0, -(yawRotation(-1.0) * session_frame.t)};
  for (int k = n; k < 2 * n; ++k) {
    graph.addKeyframe(k, to_session.apply(t.vio[k].p), to_session.apply(t.vio[k].q));
  }
  for (int k = n; k < 2 * n; k += 5) ASSERT_TRUE(graph.addLoop(testing::trueLoop(t, k, k - n)));
  ASSERT_TRUE(graph.optimize().ran);
  const std::vector<GraphKeyframe> kfs = graph.keyframes();
  double base_moved = 0.0, second_error = 0.0, vio_error = 0.0;
  for (int k = 0; k < n; ++k) base_moved = std::max(base_moved, (kfs[k].p - t.truth[k].p).norm());
  for (int k = n; k < 2 * n; ++k) {
    EXPECT_EQ(kfs[k].sequence, 1);
    second_error = std::max(second_error, (kfs[k].p - t.truth[k].p).norm());
    vio_error = std::max(vio_error, (t.vio[k].p - t.truth[k].p).norm());
  }
  std::printf("  second session: max error %.3f m (its VIO in the map frame: %.3f m)\n",
              second_error, vio_error);
  EXPECT_EQ(base_moved, 0.0);  // the base map is fixed
  EXPECT_LT(second_error, 0.1);
  // The odometry of the second session comes out in the map frame as well.
  Eigen::Vector3d p;
  Eigen::Quaterniond q;
  const int last = 2 * n - 1;
  graph.correct(to_session.apply(t.vio[last].p), to_session.apply(t.vio[last].q), &p, &q);
  EXPECT_LT((p - kfs[last].p).norm(), 1e-9);
}

// Once the second session is joined to the loaded map, a loop into the map that disagrees with
// the graph by metres (a look-alike place of the map) is refused like one within a session; the
// first loop, which joins the sessions, and the true loops after it are taken.
TEST(PoseGraph, RefusesLoopsIntoTheMapBeyondTheDriftAllowance) {
  TrajectorySettings settings;
  const DriftingTrajectory t = testing::makeDriftingTrajectory(settings);
  const int n = settings.keyframes_per_lap;
  PoseGraph graph;
  graph.loadBaseMap(firstLapAsMap(t, n));
  YawShift to_session;
  to_session.yaw = -0.7;
  to_session.t = Eigen::Vector3d(-2.0, 1.0, 0.3);
  for (int k = n; k < 2 * n; ++k) {
    graph.addKeyframe(k, to_session.apply(t.vio[k].p), to_session.apply(t.vio[k].q));
  }
  std::string why;
  // Before the sessions are joined, any plausible loop can join them.
  ASSERT_TRUE(graph.addLoop(testing::trueLoop(t, n + 10, 10), &why)) << why;
  LoopConstraint aliased = testing::trueLoop(t, n + 40, 40);
  aliased.relative_t += Eigen::Vector3d(3.0, -4.0, 0.0);  // 5 m off
  EXPECT_FALSE(graph.addLoop(aliased, &why));
  EXPECT_NE(why.find("into session 0"), std::string::npos) << why;
  EXPECT_NE(why.find("disagrees with the graph"), std::string::npos) << why;
  std::printf("  figure: 5 m off loop into the map refused: %s\n", why.c_str());
  EXPECT_TRUE(graph.addLoop(testing::trueLoop(t, n + 40, 40), &why)) << why;
}

}  // namespace
}  // namespace pose_graph
