// LoopClosure: skip rules, loops from the source into the graph, save/load of a session.
#include "pose_graph/loop_closure.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>

#include "drifting_trajectory.h"
#include "fake_loop_source.h"
#include "pose_graph/pose_graph_files.h"

namespace pose_graph {
namespace {

KeyframeInput inputAt(const testing::Pose& pose) {
  KeyframeInput input;
  input.p_vio = pose.p;
  input.q_vio = pose.q;
  return input;
}

PoseGraphParams testParams() {
  PoseGraphParams params;
  params.pose_graph_save_path = "/tmp/pose_graph_loop_closure_test/";
  return params;
}

TEST(LoopClosure, SkipsFirstKeyframesThenEverySkipCnt) {
  PoseGraphParams params = testParams();
  params.skip_cnt = 2;
  PoseGraph graph;
  auto source = std::make_unique<testing::FakeLoopSource>();
  testing::FakeLoopSource* fake = source.get();
  LoopClosure closure(params, &graph, std::move(source), 3);
  const testing::DriftingTrajectory t = testing::makeDriftingTrajectory({});
  std::vector<bool> added;
  for (int k = 0; k < 12; ++k) added.push_back(closure.addKeyframe(k, inputAt(t.vio[k])).added);
  // 3 dropped at start, then the third of every three (the original's counter).
  const std::vector<bool> expected = {false, false, false, false, false, true,
                                      false, false, true,  false, false, true};
  EXPECT_EQ(added, expected);
  EXPECT_EQ(graph.size(), 3u);
  EXPECT_EQ(fake->seen, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(graph.keyframe(1).stamp_ns, 8);
}

TEST(LoopClosure, SkipDisDropsKeyframesTooCloseToTheLastOne) {
  PoseGraphParams params = testParams();
  params.skip_dis = 0.5;  // keyframes are 0.26 m apart: every second one is kept
  PoseGraph graph;
  LoopClosure closure(params, &graph, nullptr, 0);
  const testing::DriftingTrajectory t = testing::makeDriftingTrajectory({});
  int added = 0;
  for (int k = 0; k < 20; ++k) {
    const KeyframeOutcome outcome = closure.addKeyframe(k, inputAt(t.vio[k]));
    added += outcome.added;
    if (!outcome.added) {
      EXPECT_EQ(outcome.skipped_because, "skip_dis");
    }
  }
  EXPECT_EQ(added, 10);
}

TEST(LoopClosure, DetectedLoopsBecomeGraphEdges) {
  const testing::DriftingTrajectory t = testing::makeDriftingTrajectory({});
  PoseGraph graph;
  auto source = std::make_unique<testing::FakeLoopSource>();
  source->loops[150] = testing::trueLoop(t, 150, 30);
  LoopConstraint implausible = testing::trueLoop(t, 160, 40);
  implausible.relative_t = Eigen::Vector3d(30.0, 0.0, 0.0);
  source->loops[160] = implausible;
  LoopClosure closure(testParams(), &graph, std::move(source), 0);
  for (size_t k = 0; k < t.vio.size(); ++k) {
    const KeyframeOutcome outcome = closure.addKeyframe(k, inputAt(t.vio[k]));
    ASSERT_TRUE(outcome.added);
    EXPECT_EQ(outcome.loop.has_value(), k == 150) << k;
    if (k == 160) {
      EXPECT_NE(outcome.loop_refused.find("distance"), std::string::npos);
    }
  }
  EXPECT_TRUE(graph.keyframe(150).has_loop);
  EXPECT_FALSE(graph.keyframe(160).has_loop);
  EXPECT_EQ(graph.earliestLoopIndex(), 30);
  EXPECT_TRUE(graph.optimize().ran);
}

TEST(LoopClosure, SavedSessionLoadsAsBaseMap) {
  const testing::DriftingTrajectory t = testing::makeDriftingTrajectory({});
  const PoseGraphParams params = testParams();
  std::filesystem::remove_all(params.pose_graph_save_path);
  {
    PoseGraph graph;
    LoopClosure closure(params, &graph, std::make_unique<testing::FakeLoopSource>(), 0);
    for (int k = 0; k < 50; ++k) closure.addKeyframe(k, inputAt(t.vio[k]));
    closure.save();
  }
  PoseGraph graph;
  auto source = std::make_unique<testing::FakeLoopSource>();
  testing::FakeLoopSource* fake = source.get();
  LoopClosure closure(params, &graph, std::move(source), 0);
  closure.loadPrevious();
  EXPECT_EQ(fake->seen.size(), 50u);  // the place data came back
  EXPECT_EQ(graph.size(), 50u);
  EXPECT_EQ(graph.keyframe(49).sequence, 0);
  EXPECT_EQ(closure.addKeyframe(100, inputAt(t.vio[60])).index, 50);
  EXPECT_EQ(graph.keyframe(50).sequence, 1);

  PoseGraph empty;
  LoopClosure missing(PoseGraphParams(), &empty, nullptr, 0);
  EXPECT_THROW(missing.loadPrevious(), PoseGraphFileError);
}

TEST(LoopClosure, ResetDropsTheSessionKeepsTheBaseMap) {
  const testing::DriftingTrajectory t = testing::makeDriftingTrajectory({});
  const PoseGraphParams params = testParams();
  std::filesystem::remove_all(params.pose_graph_save_path);
  PoseGraph graph;
  auto source = std::make_unique<testing::FakeLoopSource>();
  testing::FakeLoopSource* fake = source.get();
  LoopClosure closure(params, &graph, std::move(source), 0);
  for (int k = 0; k < 30; ++k) closure.addKeyframe(k, inputAt(t.vio[k]));
  closure.resetSession();
  std::cout << "  figure: keyframes after a reset without a map " << graph.size() << std::endl;
  EXPECT_EQ(graph.size(), 0u);
  EXPECT_TRUE(fake->seen.empty());
  EXPECT_EQ(closure.addKeyframe(100, inputAt(t.vio[40])).index, 0);

  for (int k = 1; k < 20; ++k) closure.addKeyframe(100 + k, inputAt(t.vio[40 + k]));
  EXPECT_EQ(closure.saveMap(params.pose_graph_save_path), 20u);
  // Loading replaces the live session; a reset then keeps the loaded map.
  for (int k = 0; k < 7; ++k) closure.addKeyframe(200 + k, inputAt(t.vio[70 + k]));
  EXPECT_EQ(closure.loadMap(params.pose_graph_save_path), 20u);
  EXPECT_EQ(graph.size(), 20u);
  for (int k = 0; k < 5; ++k) closure.addKeyframe(300 + k, inputAt(t.vio[90 + k]));
  EXPECT_EQ(graph.size(), 25u);
  EXPECT_EQ(graph.keyframe(24).sequence, 1);
  closure.resetSession();
  std::cout << "  figure: keyframes after a reset with a 20-keyframe map " << graph.size()
            << std::endl;
  EXPECT_EQ(graph.size(), 20u);
  EXPECT_EQ(fake->seen.size(), 20u);
  EXPECT_EQ(graph.keyframe(19).sequence, 0);
  EXPECT_EQ(closure.addKeyframe(400, inputAt(t.vio[100])).index, 20);
}

}  // namespace
}  // namespace pose_graph
