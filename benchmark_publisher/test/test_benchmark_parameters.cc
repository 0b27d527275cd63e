#include "benchmark_publisher/benchmark_parameters.h"

#include <gtest/gtest.h>

#include <cstdio>

#include "camera_model/config_file.h"
#include "test_utils.h"

namespace benchmark_publisher {
namespace {

TEST(BenchmarkParameters, LoadsThePackageConfig) {
  const std::string path =
      std::string(VINS_REPO_DIR) + "/benchmark_publisher/config/benchmark_publisher_config.yaml";
  const BenchmarkParameters parameters = loadBenchmarkParameters(path);
  EXPECT_EQ(parameters.alignment_mode, AlignmentMode::kYawAndTranslation);
  EXPECT_EQ(parameters.alignment_pose_count, 10);
  EXPECT_DOUBLE_EQ(parameters.time_tolerance, 0.05);
}

TEST(BenchmarkParameters, ReadsEveryKey) {
  const std::string path = test::writeTemporaryFile(
      "config.yaml", "%YAML:1.0\nalign_full_6dof: 1\nalignment_pose_count: 3\ntime_tolerance: 0.01\n");
  const BenchmarkParameters parameters = loadBenchmarkParameters(path);
  EXPECT_EQ(parameters.alignment_mode, AlignmentMode::kFull6Dof);
  EXPECT_EQ(parameters.alignment_pose_count, 3);
  EXPECT_DOUBLE_EQ(parameters.time_tolerance, 0.01);
}

TEST(BenchmarkParameters, MissingKeysTakeDefaults) {
  const std::string path = test::writeTemporaryFile("config.yaml", "%YAML:1.0\nother_key: 1\n");
  const BenchmarkParameters parameters = loadBenchmarkParameters(path);
  EXPECT_EQ(parameters.alignment_pose_count, BenchmarkParameters().alignment_pose_count);
}

void expectErrorNaming(const std::string& content, const std::string& key) {
  const std::string path = test::writeTemporaryFile("bad.yaml", "%YAML:1.0\n" + content);
  try {
    loadBenchmarkParameters(path);
    ADD_FAILURE() << "no error for " << content;
  } catch (const camera_model::ConfigError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find(key), std::string::npos) << message;
    EXPECT_NE(message.find(path), std::string::npos) << message;
  }
}

TEST(BenchmarkParameters, InvalidValuesNameKeyAndFile) {
  expectErrorNaming("alignment_pose_count: 0\n", "alignment_pose_count");
  expectErrorNaming("time_tolerance: -0.1\n", "time_tolerance");
  expectErrorNaming("time_tolerance: 0\n", "time_tolerance");
  expectErrorNaming("align_full_6dof: \"yes\"\n", "align_full_6dof");
  EXPECT_THROW(loadBenchmarkParameters("/nonexistent/config.yaml"), camera_model::ConfigError);
}

}  // namespace
}  // namespace benchmark_publisher
