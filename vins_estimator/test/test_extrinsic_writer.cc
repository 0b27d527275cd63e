// writeExtrinsic: the file reads back through the config reader with the config's own keys.
#include <camera_model/config_file.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "vins_estimator/output/extrinsic_writer.h"

namespace vins_estimator {
namespace {

TEST(ExtrinsicWriter, ReadsBackAsConfigMatrices) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("vins_extrinsic_" + std::to_string(::getpid()) + ".csv"))
                               .string();
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(1.1, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  const Eigen::Vector3d t(-0.0216401454975, -0.064676986768, 0.00981073058949);
  writeExtrinsic(path, R, t);
  // Rewriting replaces the content (the estimate changes every frame).
  writeExtrinsic(path, R, t);

  const camera_model::ConfigFile cfg(path);
  const Eigen::MatrixXd R_read = cfg.getMatrix("extrinsicRotation", 3, 3);
  const Eigen::MatrixXd t_read = cfg.getMatrix("extrinsicTranslation", 3, 1);
  const double error = std::max((R_read - R).cwiseAbs().maxCoeff(),
                                (t_read - t).cwiseAbs().maxCoeff());
  std::printf("  figure: extrinsic read-back max error = %.2e (threshold 1e-12)\n", error);
  EXPECT_LE(error, 1e-12);

  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text.rfind("%YAML", 0), 0u) << "an OpenCV FileStorage YAML, as the original writes";
  EXPECT_EQ(text.find("extrinsicRotation"), text.rfind("extrinsicRotation")) << "written once";
  std::filesystem::remove(path);
}

TEST(ExtrinsicWriter, UnwritablePathThrowsNamingIt) {
  const std::string path = "/nonexistent_folder_for_vins_test/extrinsic_parameter.csv";
  try {
    writeExtrinsic(path, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vins_estimator
