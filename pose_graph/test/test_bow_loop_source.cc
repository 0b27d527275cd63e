// BowLoopSource: the real vocabulary of support_files loads through the node's parameters, a
// real EuRoC image is described and kept (save_image), and a missing vocabulary is named.
#include "pose_graph/bow_loop_source.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "pose_graph/place_recognition/binary_vocabulary.h"

namespace pose_graph {
namespace {

PoseGraphParams eurocParams() {
  PoseGraphParams params =
      loadPoseGraphParams(std::string(VINS_REPO_DIR) + "/config/euroc/euroc_config.yaml");
  applyNodeParams(std::string(VINS_REPO_DIR) + "/config/../", 0, 0.0, 0.0, 0.0, &params);
  return params;
}

TEST(BowLoopSource, DescribesAndKeepsRealKeyframes) {
  const std::string dir = std::string(VINS_SHARED_DATA_DIR) + "/euroc_v101_micro/mav0/cam0/data";
  if (!std::filesystem::is_directory(dir)) GTEST_SKIP() << "no EuRoC images in " << dir;
  std::vector<std::string> images;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    images.push_back(entry.path().string());
  }
  std::sort(images.begin(), images.end());
  ASSERT_FALSE(images.empty());
  BowLoopSource source(eurocParams());
  KeyframeInput input;
  input.image = cv::imread(images.front(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(input.image.empty());
  // The first keyframe has nothing older to close a loop with.
  EXPECT_FALSE(source.addKeyframe(0, input, true).has_value());
  EXPECT_FALSE(source.lastDetection().rejection.empty());
  const cv::Mat kept = source.keyframeImage(0);  // save_image is 1 in the EuRoC config
  ASSERT_FALSE(kept.empty());
  EXPECT_EQ(kept.size(), input.image.size());
  EXPECT_TRUE(source.keyframeImage(5).empty());
}

TEST(BowLoopSource, MissingVocabularyIsNamed) {
  PoseGraphParams params = eurocParams();
  params.support_files_path = "/tmp/pose_graph_no_vocabulary_here/";
  try {
    BowLoopSource source(params);
    FAIL() << "expected a vocabulary error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("pose_graph_no_vocabulary_here"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace pose_graph
