#include "pose_graph/pose_graph_params.h"

#include <camera_model/config_file.h>
#include <gtest/gtest.h>
#include <vins_test/config_variants.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

namespace pose_graph {
namespace {

using vins_test::kEurocConfig;
using vins_test::readFile;

// The EuRoC config with `line_regex` replaced by `replacement` and output_path redirected.
std::string variantConfig(const std::string& name, const std::string& line_regex,
                          const std::string& replacement,
                          const std::string& output_path = "/tmp/pose_graph_params_test_out/") {
  return vins_test::variantConfig("pose_graph_params_test", name, line_regex, replacement,
                                  output_path);
}

void expectKeyError(const std::string& config, const std::string& key) {
  vins_test::expectKeyError([](const std::string& path) { loadPoseGraphParams(path); }, config, key);
}

TEST(PoseGraphParams, LoadsEurocConfig) {
  const PoseGraphParams p = loadPoseGraphParams(variantConfig("ok", "", ""));
  EXPECT_TRUE(p.loop_closure);
  EXPECT_FALSE(p.load_previous_pose_graph);
  EXPECT_FALSE(p.fast_relocalization);
  EXPECT_TRUE(p.save_image);
  EXPECT_EQ(p.image_topic, "/cam0/image_raw");
  EXPECT_EQ(p.pose_graph_save_path, "/tmp/vins_output/pose_graph/");
  EXPECT_EQ(p.result_csv, "/tmp/pose_graph_params_test_out/vins_result_loop.csv");
  EXPECT_DOUBLE_EQ(p.visualize_camera_size, 0.4);
  ASSERT_TRUE(p.camera);
  EXPECT_EQ(p.camera->imageWidth(), 752);
  EXPECT_NEAR(p.R_bc(1, 0), 0.999557249008, 1e-6);
  EXPECT_NEAR(p.t_bc.z(), 0.00981073058949, 1e-12);
  EXPECT_NEAR((p.R_bc * p.R_bc.transpose() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
}

TEST(PoseGraphParams, MissingKeyIsNamed) {
  expectKeyError(variantConfig("missing_loop", "loop_closure: .*\n", ""), "loop_closure");
  expectKeyError(variantConfig("missing_save", "pose_graph_save_path: .*\n", ""),
                 "pose_graph_save_path");
  expectKeyError(variantConfig("missing_topic", "image_topic: .*\n", ""), "image_topic");
  expectKeyError(variantConfig("missing_fx", "   fx: .*\n", ""),
                 "projection_parameters.fx");
  expectKeyError(variantConfig("missing_rot", "extrinsicRotation: !!opencv-matrix",
                               "renamedRotation: !!opencv-matrix"),
                 "extrinsicRotation");
}

TEST(PoseGraphParams, BadValueIsNamed) {
  expectKeyError(variantConfig("type_bool", "fast_relocalization: .*", "fast_relocalization: 0.5"),
                 "fast_relocalization");
  expectKeyError(variantConfig("range_size", "visualize_camera_size: .*",
                               "visualize_camera_size: -1"),
                 "visualize_camera_size");
  expectKeyError(variantConfig("empty_topic", "image_topic: .*", "image_topic: \"\""),
                 "image_topic");
  expectKeyError(variantConfig("bad_rot", "data: \\[0.0148655429818", "data: [2.0148655429818"),
                 "extrinsicRotation");
}

TEST(PoseGraphParams, LoadingNeedsAnExistingSaveFolder) {
  const std::string path = variantConfig("load_missing", "load_previous_pose_graph: 0",
                                         "load_previous_pose_graph: 1");
  std::string text = readFile(path);
  text = std::regex_replace(text, std::regex("pose_graph_save_path: .*"),
                            "pose_graph_save_path: \"/tmp/pose_graph_no_such_folder/\"");
  std::ofstream(path) << text;
  expectKeyError(path, "pose_graph_save_path");
}

TEST(PoseGraphParams, UnwritableOutputPathIsNamed) {
  expectKeyError(variantConfig("unwritable", "", "", "/proc/vins_cannot_write_here/"),
                 "output_path");
}

TEST(PoseGraphParams, NodeParams) {
  PoseGraphParams p = loadPoseGraphParams(variantConfig("node", "", ""));
  applyNodeParams(std::string(VINS_REPO_DIR) + "/config/../", 2, 0.5, 1.0, -3.0, &p);
  EXPECT_EQ(p.skip_cnt, 2);
  EXPECT_DOUBLE_EQ(p.skip_dis, 0.5);
  EXPECT_DOUBLE_EQ(p.visualization_shift_y, -3.0);
  EXPECT_TRUE(std::filesystem::is_directory(p.support_files_path)) << p.support_files_path;
  auto expectParamError = [&](const std::string& name, const std::string& folder, int skip_cnt,
                              double skip_dis, double shift_x) {
    try {
      applyNodeParams(folder, skip_cnt, skip_dis, shift_x, 0.0, &p);
      FAIL() << "expected an error naming " << name;
    } catch (const camera_model::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("'" + name + "'"), std::string::npos) << e.what();
    }
  };
  const std::string repo = VINS_REPO_DIR;
  expectParamError("skip_cnt", repo, -1, 0.0, 0.0);
  expectParamError("skip_dis", repo, 0, -0.1, 0.0);
  expectParamError("visualization_shift_x", repo, 0, 0.0, std::nan(""));
  expectParamError("vins_folder", "", 0, 0.0, 0.0);
  expectParamError("vins_folder", "/tmp/pose_graph_no_such_folder/", 0, 0.0, 0.0);
}

}  // namespace
}  // namespace pose_graph
