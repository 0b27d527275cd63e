// LoopClosure: skip rules, loops from the source into the graph, save/load of a session.
#include "pose_graph/loop_closure.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>

#include "drifting_trajectory.h"
#include "pose_graph/pose_graph_files.h"

namespace pose_graph {
namespace {

// Returns the true loop for the keyframes it was told about; records what it saw.
class FakeLoopSource : public LoopSource {
 public:
  std::map<int, LoopConstraint> loops;  // by the index the graph gives the keyframe
  std::vector<int> seen;
  std::string saved_to, loaded_from;

  std::optional<LoopConstraint> addKeyframe(int index, const KeyframeInput&, bool detect) override {
    seen.push_back(index);
    const auto it = loops.find(index);
    if (!detect || it == loops.end()) return std::nullopt;
    return it->second;
  }
  void setExtrinsic(const Eigen::Matrix3d&, const Eigen::Vector3d&) override {}
  cv::Mat keyframeImage(int) const override { return cv::Mat(); }
  void save(const std::string& folder) const override {
    const_cast<FakeLoopSource*>(this)->saved_to = folder;
  }
  void load(const std::string& folder) override { loaded_from = folder; }
};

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
  auto source = std::make_unique<FakeLoopSource>();
  FakeLoopSource* fake = source.get();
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
  auto source = std::make_unique<FakeLoopSource>();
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
    auto source = std::make_unique<FakeLoopSource>();
    FakeLoopSource* fake = source.get();
    LoopClosure closure(params, &graph, std::move(source), 0);
    for (int k = 0; k < 50; ++k) closure.addKeyframe(k, inputAt(t.vio[k]));
    closure.save();
    EXPECT_EQ(fake->saved_to, params.pose_graph_save_path);
  }
  PoseGraph graph;
  auto source = std::make_unique<FakeLoopSource>();
  FakeLoopSource* fake = source.get();
  LoopClosure closure(params, &graph, std::move(source), 0);
  closure.loadPrevious();
  EXPECT_EQ(fake->loaded_from, params.pose_graph_save_path);
  EXPECT_EQ(graph.size(), 50u);
  EXPECT_EQ(graph.keyframe(49).sequence, 0);
  EXPECT_EQ(closure.addKeyframe(100, inputAt(t.vio[60])).index, 50);
  EXPECT_EQ(graph.keyframe(50).sequence, 1);

  PoseGraph empty;
  LoopClosure missing(PoseGraphParams(), &empty, nullptr, 0);
  EXPECT_THROW(missing.loadPrevious(), PoseGraphFileError);
}

}  // namespace
}  // namespace pose_graph
