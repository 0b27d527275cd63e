// vins_result_loop.csv format and the save/load round trip of the graph.
#include "pose_graph/pose_graph_files.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "drifting_trajectory.h"

namespace pose_graph {
namespace {

const std::string kFolder = "/tmp/pose_graph_files_test/";

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<GraphKeyframe> optimizedGraph() {
  const testing::DriftingTrajectory t = testing::makeDriftingTrajectory({});
  PoseGraph graph;
  testing::addVioKeyframes(t, &graph);
  for (int k = 130; k < 240; k += 10) EXPECT_TRUE(graph.addLoop(testing::trueLoop(t, k, k - 120)));
  EXPECT_TRUE(graph.optimize().ran);
  return graph.keyframes();
}

TEST(LoopResultCsv, LineFormat) {
  GraphKeyframe kf;
  kf.stamp_ns = 1403715273262142976LL;
  kf.p = Eigen::Vector3d(1.0, -2.5, 0.123456);
  kf.q = Eigen::Quaterniond(0.5, 0.5, -0.5, 0.5);
  EXPECT_EQ(formatLoopResultLine(kf),
            "1403715273262142976,1.00000,-2.50000,0.12346,0.50000,0.50000,-0.50000,0.50000,");
}

TEST(LoopResultCsv, OneLinePerKeyframeRewritten) {
  std::filesystem::create_directories(kFolder);
  const std::string path = kFolder + "vins_result_loop.csv";
  const std::vector<GraphKeyframe> kfs = optimizedGraph();
  writeLoopResultCsv(path, kfs);
  writeLoopResultCsv(path, kfs);  // rewritten, not appended
  std::istringstream lines(readFile(path));
  const std::regex format(R"(^\d+(,-?\d+\.\d{5}){7},$)");
  std::string line;
  size_t count = 0;
  while (std::getline(lines, line)) {
    EXPECT_TRUE(std::regex_match(line, format)) << line;
    EXPECT_EQ(line, formatLoopResultLine(kfs[count]));
    ++count;
  }
  EXPECT_EQ(count, kfs.size());
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  EXPECT_THROW(writeLoopResultCsv("/proc/no_such_folder/x.csv", kfs), PoseGraphFileError);
}

TEST(PoseGraphFile, SaveLoadRoundTrip) {
  std::filesystem::create_directories(kFolder);
  const std::string path = kFolder + "pose_graph.txt";
  const std::vector<GraphKeyframe> saved = optimizedGraph();
  savePoseGraph(path, saved);
  const std::vector<GraphKeyframe> loaded = loadPoseGraph(path);
  ASSERT_EQ(loaded.size(), saved.size());
  int loops = 0;
  for (size_t k = 0; k < saved.size(); ++k) {
    const GraphKeyframe &a = saved[k], &b = loaded[k];
    EXPECT_EQ(a.index, b.index);
    EXPECT_EQ(a.stamp_ns, b.stamp_ns);
    EXPECT_EQ(a.sequence, b.sequence);
    EXPECT_EQ(a.p_vio, b.p_vio);
    EXPECT_EQ(a.p, b.p);
    EXPECT_LT(a.q.angularDistance(b.q), 1e-12);
    EXPECT_LT(a.q_vio.angularDistance(b.q_vio), 1e-12);
    EXPECT_EQ(a.has_loop, b.has_loop);
    if (!a.has_loop) continue;
    ++loops;
    EXPECT_EQ(a.loop.old_index, b.loop.old_index);
    EXPECT_EQ(a.loop.relative_t, b.loop.relative_t);
    EXPECT_EQ(a.loop.relative_yaw, b.loop.relative_yaw);
    EXPECT_EQ(a.loop.inliers, b.loop.inliers);
    EXPECT_LT(a.loop.relative_q.angularDistance(b.loop.relative_q), 1e-12);
  }
  EXPECT_EQ(loops, 11);
  // The loaded graph is a usable base map.
  PoseGraph graph;
  graph.loadBaseMap(loaded);
  EXPECT_EQ(graph.earliestLoopIndex(), 10);
  EXPECT_EQ(graph.keyframe(5).sequence, 0);
}

void expectLoadError(const std::string& name, const std::string& text, const std::string& what) {
  const std::string path = kFolder + name;
  std::filesystem::create_directories(kFolder);
  std::ofstream(path) << text;
  try {
    loadPoseGraph(path);
    FAIL() << "expected an error for " << name;
  } catch (const PoseGraphFileError& e) {
    const std::string message = e.what();
    std::printf("  error: %s\n", message.c_str());
    EXPECT_NE(message.find(path), std::string::npos) << message;
    EXPECT_NE(message.find(what), std::string::npos) << message;
  }
}

TEST(PoseGraphFile, ClearErrors) {
  std::filesystem::create_directories(kFolder);
  const std::string good_path = kFolder + "good.txt";
  std::vector<GraphKeyframe> kfs = optimizedGraph();
  kfs.resize(12);
  savePoseGraph(good_path, kfs);
  const std::string good = readFile(good_path);
  std::vector<std::string> lines;
  {
    std::istringstream in(good);
    std::string line;
    while (std::getline(in, line)) lines.push_back(line);
  }
  auto join = [](const std::vector<std::string>& v) {
    std::string s;
    for (const std::string& l : v) s += l + "\n";
    return s;
  };
  EXPECT_THROW(loadPoseGraph(kFolder + "missing.txt"), PoseGraphFileError);
  expectLoadError("not_a_graph.txt", "hello\n", "not a pose graph file");
  expectLoadError("truncated.txt", join({lines.begin(), lines.end() - 2}), "ends after 10 of 12");
  std::vector<std::string> bad = lines;
  bad[5] = bad[5].substr(0, bad[5].size() / 2);
  expectLoadError("short_line.txt", join(bad), "line 6: expected 28 numbers");
  bad = lines;
  bad[4] = "7" + bad[4].substr(1);
  expectLoadError("index.txt", join(bad), "index 7, expected 1");
  bad = lines;
  // Keyframe 3 has no loop: its relative_q is the identity, "1 0 0 0".
  bad[6] = std::regex_replace(bad[6], std::regex(" 1 0 0 0 "), " 2 0 0 0 ",
                              std::regex_constants::format_first_only);
  expectLoadError("quaternion.txt", join(bad), "quaternion of norm");
}

}  // namespace
}  // namespace pose_graph
