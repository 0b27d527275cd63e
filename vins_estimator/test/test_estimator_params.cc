#include "vins_estimator/estimator_params.h"

#include <camera_model/camera.h>
#include <camera_model/config_file.h>
#include <gtest/gtest.h>
#include <vins_test/config_variants.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

namespace vins_estimator {
namespace {

using vins_test::kEurocConfig;
using vins_test::readFile;

// The EuRoC config with `line_regex` replaced by `replacement` and output_path redirected.
std::string variantConfig(const std::string& name, const std::string& line_regex,
                          const std::string& replacement,
                          const std::string& output_path = "/tmp/vins_params_test_out/") {
  return vins_test::variantConfig("vins_params_test", name, line_regex, replacement,
                                  output_path);
}

void expectKeyError(const std::string& config, const std::string& key) {
  vins_test::expectKeyError([](const std::string& path) { loadEstimatorParams(path); }, config, key);
}

TEST(EstimatorParams, LoadsEurocConfig) {
  const EstimatorParams p = loadEstimatorParams(variantConfig("ok", "", ""));
  EXPECT_EQ(p.imu_topic, "/imu0");
  EXPECT_EQ(p.image_width, 752);
  EXPECT_EQ(p.extrinsic_mode, ExtrinsicMode::kFixed);
  EXPECT_NEAR(p.R_bc(1, 0), 0.999557249008, 1e-6);
  EXPECT_NEAR(p.t_bc.z(), 0.00981073058949, 1e-12);
  EXPECT_NEAR((p.R_bc * p.R_bc.transpose() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(p.acc_n, 0.08);
  EXPECT_DOUBLE_EQ(p.g_norm, 9.81007);
  EXPECT_EQ(p.max_num_iterations, 8);
  EXPECT_EQ(p.window_solver, WindowSolver::kSchurDogleg);
  EXPECT_NEAR(p.minParallaxNormalized(), 10.0 / 460.0, 1e-12);
  EXPECT_EQ(p.result_csv, "/tmp/vins_params_test_out/vins_result_no_loop.csv");
}

TEST(EstimatorParams, WindowSolverIsOptional) {
  // Not a key of the original: configs without it get the specialized solver.
  const auto solver = [](const std::string& name, const std::string& line) {
    return loadEstimatorParams(variantConfig(name, "window_solver: .*\n", line)).window_solver;
  };
  EXPECT_EQ(solver("no_solver", ""), WindowSolver::kSchurDogleg);
  EXPECT_EQ(solver("ceres", "window_solver: \"ceres\"\n"), WindowSolver::kCeresDogleg);
  expectKeyError(variantConfig("bad_solver", "window_solver: .*", "window_solver: \"lm\""),
                 "window_solver");
}

TEST(EstimatorParams, MissingKeyIsNamed) {
  expectKeyError(variantConfig("missing", "acc_n: .*\n", ""), "acc_n");
  expectKeyError(variantConfig("missing_rot", "extrinsicRotation: !!opencv-matrix",
                               "renamedRotation: !!opencv-matrix"),
                 "extrinsicRotation");
}

TEST(EstimatorParams, WrongTypeIsNamed) {
  expectKeyError(variantConfig("type_int", "max_num_iterations: .*", "max_num_iterations: 8.5"),
                 "max_num_iterations");
  expectKeyError(variantConfig("type_str", "gyr_n: .*", "gyr_n: \"fast\""), "gyr_n");
}

TEST(EstimatorParams, OutOfRangeIsNamed) {
  expectKeyError(variantConfig("range_g", "g_norm: .*", "g_norm: 20.0"), "g_norm");
  expectKeyError(variantConfig("range_ext", "estimate_extrinsic: .*", "estimate_extrinsic: 3"),
                 "estimate_extrinsic");
  expectKeyError(variantConfig("range_time", "max_solver_time: .*", "max_solver_time: -1"),
                 "max_solver_time");
}

TEST(EstimatorParams, NonRotationExtrinsicIsNamed) {
  expectKeyError(variantConfig("bad_rot", "data: \\[0.0148655429818", "data: [2.0148655429818"),
                 "extrinsicRotation");
}

TEST(EstimatorParams, CalibrationModeNeedsNoMatrices) {
  const std::string path = variantConfig("calib", "estimate_extrinsic: .*", "estimate_extrinsic: 2");
  const EstimatorParams p = loadEstimatorParams(path);
  EXPECT_EQ(p.extrinsic_mode, ExtrinsicMode::kCalibrate);
}

TEST(EstimatorParams, OutputPathIsCreated) {
  const std::string folder = "/tmp/vins_params_test_created/nested/";
  std::filesystem::remove_all("/tmp/vins_params_test_created");
  const EstimatorParams p = loadEstimatorParams(variantConfig("create", "", "", folder));
  EXPECT_TRUE(std::filesystem::is_directory(folder));
  EXPECT_EQ(p.output_path, folder);
}

TEST(EstimatorParams, UnwritableOutputPathIsNamed) {
  // /proc does not accept new folders, even for root.
  expectKeyError(variantConfig("unwritable", "", "", "/proc/vins_cannot_write_here/"),
                 "output_path");
}

// The output frame names are optional: the original's names by default, the user's when given,
// and a name tf2 would refuse is an error naming its key.
TEST(EstimatorParams, OutputFramesDefaultToTheOriginalsAndCanBeRenamed) {
  const EstimatorParams defaults = loadEstimatorParams(variantConfig("frames_default", "", ""));
  EXPECT_EQ(defaults.frames.world, "world");
  EXPECT_EQ(defaults.frames.body, "body");
  EXPECT_EQ(defaults.frames.camera, "camera");
  EXPECT_EQ(defaults.frames.odometry_child, "body");
  EXPECT_FALSE(defaults.frames.twist_in_child_frame);
  EXPECT_TRUE(defaults.publish_covariance);
  EXPECT_FALSE(loadEstimatorParams(variantConfig("no_covariance", "acc_n: ",
                                                 "publish_covariance: 0\nacc_n: "))
                   .publish_covariance);

  const EstimatorParams renamed = loadEstimatorParams(variantConfig(
      "frames_renamed", "acc_n: ",
      "world_frame_id: odom\nbody_frame_id: imu_link\ncamera_frame_id: cam0\n"
      "odometry_twist_in_child_frame: 1\nacc_n: "));
  EXPECT_EQ(renamed.frames.world, "odom");
  EXPECT_EQ(renamed.frames.body, "imu_link");
  EXPECT_EQ(renamed.frames.camera, "cam0");
  EXPECT_EQ(renamed.frames.odometry_child, "imu_link");  // follows body_frame_id
  EXPECT_TRUE(renamed.frames.twist_in_child_frame);
}

TEST(EstimatorParams, StaticInitializationFollowsItsKeys) {
  const EstimatorParams defaults = loadEstimatorParams(variantConfig("static_default", "", ""));
  EXPECT_FALSE(defaults.static_initialization);
  const EstimatorParams on = loadEstimatorParams(variantConfig(
      "static_on", "acc_n: ",
      "static_initialization: 1\nstatic_initialization_duration: 0.5\nacc_n: "));
  EXPECT_TRUE(on.static_initialization);
  EXPECT_DOUBLE_EQ(on.static_initialization_duration, 0.5);
  EXPECT_TRUE(defaults.publish_rest_pose);
  EXPECT_FALSE(loadEstimatorParams(variantConfig("rest_pose_off", "acc_n: ",
                                                 "publish_rest_pose: 0\nacc_n: "))
                   .publish_rest_pose);
  expectKeyError(variantConfig("static_bad", "acc_n: ",
                               "static_initialization_duration: 0.01\nacc_n: "),
                 "static_initialization_duration");
}

TEST(EstimatorParams, BiasInstabilityAdaptationFollowsItsKey) {
  EXPECT_TRUE(loadEstimatorParams(variantConfig("walk_default", "", "")).bias_instability_adaptation);
  EXPECT_FALSE(loadEstimatorParams(variantConfig("walk_off", "acc_n: ",
                                                 "bias_instability_adaptation: 0\nacc_n: "))
                   .bias_instability_adaptation);
  expectKeyError(variantConfig("walk_bad", "acc_n: ", "bias_instability_adaptation: maybe\nacc_n: "),
                 "bias_instability_adaptation");
}

// A wide lens is weighted per ray by default, a pinhole uniformly (the original's); the key
// overrides either way.
TEST(EstimatorParams, LensWeightingDefaultsByCameraModel) {
  const std::string fisheye_config = std::string(VINS_REPO_DIR) + "/config/tum_vi/tum_vi_config.yaml";
  const auto fisheyeVariant = [&](const std::string& name, const std::string& extra) {
    std::string text = readFile(fisheye_config);
    text = std::regex_replace(text, std::regex("output_path: .*"),
                              "output_path: \"/tmp/vins_params_test_out/\"");
    text = std::regex_replace(text, std::regex("acc_n: "), extra + "acc_n: ");
    const std::string path = "/tmp/vins_params_test_" + name + ".yaml";
    std::ofstream(path) << text;
    return path;
  };
  const EstimatorParams fisheye = loadEstimatorParams(fisheyeVariant("kb_default", ""));
  ASSERT_NE(fisheye.weighting_lens, nullptr);
  EXPECT_EQ(fisheye.weighting_lens->modelType(), camera_model::ModelType::kKannalaBrandt);
  EXPECT_EQ(loadEstimatorParams(fisheyeVariant("kb_off", "lens_weighting: 0\n")).weighting_lens,
            nullptr);
  EXPECT_EQ(loadEstimatorParams(variantConfig("pinhole_default", "", "")).weighting_lens, nullptr);
  const EstimatorParams pinhole_on =
      loadEstimatorParams(variantConfig("pinhole_on", "acc_n: ", "lens_weighting: 1\nacc_n: "));
  ASSERT_NE(pinhole_on.weighting_lens, nullptr);
  EXPECT_EQ(pinhole_on.weighting_lens->modelType(), camera_model::ModelType::kPinhole);
  expectKeyError(variantConfig("lens_bad", "acc_n: ", "lens_weighting: 2\nacc_n: "),
                 "lens_weighting");
}

TEST(EstimatorParams, BadFrameNamesAreNamed) {
  expectKeyError(variantConfig("frame_slash", "acc_n: ", "world_frame_id: /odom\nacc_n: "),
                 "world_frame_id");
  expectKeyError(variantConfig("frame_space", "acc_n: ", "body_frame_id: \"imu link\"\nacc_n: "),
                 "body_frame_id");
  expectKeyError(variantConfig("frame_empty", "acc_n: ", "camera_frame_id: \"\"\nacc_n: "),
                 "camera_frame_id");
  expectKeyError(variantConfig("frame_same", "acc_n: ", "world_frame_id: body\nacc_n: "),
                 "world_frame_id");
}

}  // namespace
}  // namespace vins_estimator
