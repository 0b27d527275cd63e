// vins_result_loop.csv format; map folders: round trip, and every kind of bad map refused with
// a clear error that leaves the session unchanged.
#include "pose_graph/pose_graph_files.h"

#include <camera_model/pinhole_camera.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <regex>
#include <sstream>

#include "drifting_trajectory.h"
#include "fake_loop_source.h"
#include "pose_graph/loop_closure.h"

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

camera_model::CameraConstPtr pinholeCamera(double fx) {
  camera_model::PinholeParameters p;
  p.image_width = 752;
  p.image_height = 480;
  p.k1 = -0.28;
  p.k2 = 0.07;
  p.fx = fx;
  p.fy = 457.3;
  p.cx = 367.2;
  p.cy = 248.4;
  return std::make_shared<camera_model::PinholeCamera>(p);
}

TEST(MapFile, SaveLoadRoundTrip) {
  const std::string folder = kFolder + "round_trip/";
  std::filesystem::remove_all(folder);
  PoseGraphMap saved;
  saved.identity.vocabulary = "brief_k10L4.bin 481424 0123456789abcdef";
  saved.identity.camera = describeCamera(*pinholeCamera(458.654));
  saved.keyframes = optimizedGraph();
  saved.place_data = std::string("place\0data", 10);
  saveMap(folder, saved);
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(folder),
                          std::filesystem::directory_iterator()), 2);  // no temporary left
  const PoseGraphMap loaded = loadMap(folder);
  EXPECT_EQ(loaded.identity.vocabulary, saved.identity.vocabulary);
  EXPECT_EQ(loaded.identity.camera, saved.identity.camera);
  EXPECT_EQ(loaded.place_data, saved.place_data);
  ASSERT_EQ(loaded.keyframes.size(), saved.keyframes.size());
  int loops = 0;
  for (size_t k = 0; k < saved.keyframes.size(); ++k) {
    const GraphKeyframe &a = saved.keyframes[k], &b = loaded.keyframes[k];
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
  std::cout << "  figure: " << loaded.keyframes.size() << " keyframes, " << loops
            << " loops round-tripped" << std::endl;
  EXPECT_EQ(loops, 11);
  // The loaded graph is a usable base map.
  PoseGraph graph;
  graph.loadBaseMap(loaded.keyframes);
  EXPECT_EQ(graph.earliestLoopIndex(), 10);
  EXPECT_EQ(graph.keyframe(5).sequence, 0);
}

TEST(MapFile, CameraDescriptionSeesIntrinsicsAndDistortion) {
  const std::string camera = describeCamera(*pinholeCamera(458.654));
  std::cout << "  figure: camera '" << camera << "'" << std::endl;
  EXPECT_EQ(camera.rfind("PINHOLE 752 480 367.200 248.400 ", 0), 0u) << camera;
  EXPECT_NE(camera, describeCamera(*pinholeCamera(458.7)));
}

// A session (graph + closure with a fake place source) that a map is loaded into.
struct Session {
  explicit Session(const std::string& vocabulary = "vocabulary_a 10 00000000000000aa",
                   double fx = 458.654) {
    PoseGraphParams params;
    params.camera = pinholeCamera(fx);
    auto fake = std::make_unique<testing::FakeLoopSource>();
    fake->vocabulary = vocabulary;
    source = fake.get();
    closure = std::make_unique<LoopClosure>(params, &graph, std::move(fake), 0);
  }
  void addKeyframes(int count) {
    const testing::DriftingTrajectory t = testing::makeDriftingTrajectory({});
    for (int k = 0; k < count; ++k) {
      KeyframeInput input;
      input.p_vio = t.vio[k].p;
      input.q_vio = t.vio[k].q;
      closure->addKeyframe(k, input);
    }
  }
  PoseGraph graph;
  testing::FakeLoopSource* source = nullptr;
  std::unique_ptr<LoopClosure> closure;
};

// A good map of 30 keyframes in `folder` (built by a default Session).
void saveGoodMap(const std::string& folder) {
  std::filesystem::remove_all(folder);
  Session builder;
  builder.addKeyframes(30);
  EXPECT_EQ(builder.closure->saveMap(folder), 30u);
}

// Loading `folder` into a fresh session and into one with 12 keyframes fails with a message
// naming `file` and containing `reason`; neither session changes.
void expectRefused(const std::string& folder, const std::string& file, const std::string& reason,
                   const std::string& vocabulary = "vocabulary_a 10 00000000000000aa",
                   double fx = 458.654) {
  for (int existing : {0, 12}) {
    Session session(vocabulary, fx);
    session.addKeyframes(existing);
    try {
      session.closure->loadMap(folder);
      ADD_FAILURE() << "the map in " << folder << " loaded";
    } catch (const PoseGraphFileError& e) {
      const std::string message = e.what();
      if (existing == 0) std::cout << "  figure: error '" << message << "'" << std::endl;
      EXPECT_NE(message.find(file), std::string::npos) << message;
      EXPECT_NE(message.find(reason), std::string::npos) << message;
    }
    EXPECT_EQ(session.graph.size(), static_cast<size_t>(existing));
    EXPECT_EQ(session.source->seen.size(), static_cast<size_t>(existing));
  }
}

std::string graphFile(const std::string& folder) { return folder + kMapGraphFile; }

void writeFile(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

TEST(MapFile, GoodMapLoadsIntoARunningSession) {
  const std::string folder = kFolder + "good/";
  saveGoodMap(folder);
  Session session;
  session.addKeyframes(12);
  EXPECT_EQ(session.closure->loadMap(folder), 30u);
  EXPECT_EQ(session.graph.size(), 30u);
  EXPECT_EQ(session.source->seen.size(), 30u);
  EXPECT_EQ(session.graph.keyframe(29).sequence, 0);
}

TEST(MapFile, MissingFileIsRefused) {
  const std::string folder = kFolder + "missing/";
  std::filesystem::remove_all(folder);
  expectRefused(folder, graphFile(folder), "missing");
  saveGoodMap(folder);
  std::filesystem::remove(folder + kMapPlaceFile);
  expectRefused(folder, folder + kMapPlaceFile, "missing");
}

TEST(MapFile, TruncatedFileIsRefused) {
  const std::string folder = kFolder + "truncated/";
  saveGoodMap(folder);
  const std::string text = readFile(graphFile(folder));
  writeFile(graphFile(folder), text.substr(0, text.size() / 2));
  expectRefused(folder, graphFile(folder), "truncated");
  writeFile(graphFile(folder), text.substr(0, text.size() - 1));  // only the last newline lost
  expectRefused(folder, graphFile(folder), "truncated");
}

TEST(MapFile, BitFlipIsRefused) {
  const std::string folder = kFolder + "bit_flip/";
  saveGoodMap(folder);
  std::string text = readFile(graphFile(folder));
  const size_t at = text.find('.', text.size() / 2) + 1;  // a digit of some pose
  text[at] ^= 0x01;
  writeFile(graphFile(folder), text);
  expectRefused(folder, graphFile(folder), "corrupt (checksum mismatch)");

  saveGoodMap(folder);
  std::string place = readFile(folder + kMapPlaceFile);
  place[place.size() / 2] ^= 0x01;
  writeFile(folder + kMapPlaceFile, place);
  expectRefused(folder, folder + kMapPlaceFile, "not the place data");
}

TEST(MapFile, ForeignFileIsRefused) {
  const std::string folder = kFolder + "foreign/";
  saveGoodMap(folder);
  writeFile(graphFile(folder), "\x89PNG\r\n\x1a\n binary junk");
  expectRefused(folder, graphFile(folder), "not a pose graph map file");
  writeFile(graphFile(folder), "");
  expectRefused(folder, graphFile(folder), "not a pose graph map file");
}

TEST(MapFile, WrongVersionIsRefused) {
  const std::string folder = kFolder + "version/";
  saveGoodMap(folder);
  std::string text = readFile(graphFile(folder));
  text.replace(0, text.find('\n'), "vins_pose_graph_format 1");  // the format before headers
  writeFile(graphFile(folder), text);
  expectRefused(folder, graphFile(folder), "map format version 1, this build reads version 2");
}

TEST(MapFile, OtherVocabularyIsRefused) {
  const std::string folder = kFolder + "vocabulary/";
  saveGoodMap(folder);
  expectRefused(folder, graphFile(folder), "built with another vocabulary",
                "vocabulary_b 10 00000000000000bb");
}

TEST(MapFile, OtherCameraIsRefused) {
  const std::string folder = kFolder + "camera/";
  saveGoodMap(folder);
  expectRefused(folder, graphFile(folder), "built with another camera",
                "vocabulary_a 10 00000000000000aa", 460.0);
}

TEST(MapFile, CameraComparisonToleratesRoundingOnly) {
  const std::string camera = describeCamera(*pinholeCamera(458.654));
  // The last printed digit of one probe pixel off by 2 (another CPU's rounding): same camera.
  std::string rounded = camera;
  const size_t last_digit = rounded.size() - 1;
  rounded[last_digit] = rounded[last_digit] >= '8' ? rounded[last_digit] - 2 : rounded[last_digit] + 2;
  const std::string refocused = describeCamera(*pinholeCamera(458.7));  // 0.046 px at 20 deg
  std::cout << "  figure: '" << camera.substr(camera.size() - 16) << "' vs '"
            << rounded.substr(rounded.size() - 16) << "'" << std::endl;
  EXPECT_TRUE(sameCamera(camera, camera));
  EXPECT_TRUE(sameCamera(camera, rounded));
  EXPECT_FALSE(sameCamera(camera, refocused));
  EXPECT_FALSE(sameCamera(camera, camera + " 1.000"));  // another number of probes
  EXPECT_FALSE(sameCamera(camera, "KANNALA_BRANDT" + camera.substr(camera.find(' '))));
  EXPECT_FALSE(sameCamera(camera, MapIdentity::kNone));
  EXPECT_TRUE(sameCamera(MapIdentity::kNone, MapIdentity::kNone));
}

TEST(MapFile, MapWithoutPlaceDataIsRefusedWhenLookingForLoops) {
  const std::string folder = kFolder + "no_place_data/";
  std::filesystem::remove_all(folder);
  PoseGraphParams params;
  params.camera = pinholeCamera(458.654);
  PoseGraph graph;
  LoopClosure poses_only(params, &graph, nullptr, 0);
  EXPECT_EQ(poses_only.saveMap(folder), 0u);
  EXPECT_FALSE(std::filesystem::exists(folder + kMapPlaceFile));
  expectRefused(folder, graphFile(folder), "has no place data");
  // Without loop detection the same session loads it (poses only).
  PoseGraph other;
  LoopClosure also_poses_only(params, &other, nullptr, 0);
  EXPECT_EQ(also_poses_only.loadMap(folder), 0u);
}

}  // namespace
}  // namespace pose_graph
