// Helpers shared by the camera-model tests: pixel grids, round-trip and Jacobian checks.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "camera_model/camera.h"

namespace camera_model {
namespace testing_utils {

// Pixels every `step` px over the whole image, always including the last row/column and the four
// corners, plus the half-pixel outer border (-0.5 .. size - 0.5) where the distortion is strongest.
inline std::vector<Eigen::Vector2d> imageGrid(const Camera& camera, double step) {
  std::vector<double> us{-0.5};
  std::vector<double> vs{-0.5};
  for (double u = 0.0; u < camera.imageWidth() - 1; u += step) us.push_back(u);
  for (double v = 0.0; v < camera.imageHeight() - 1; v += step) vs.push_back(v);
  us.push_back(camera.imageWidth() - 1.0);
  us.push_back(camera.imageWidth() - 0.5);
  vs.push_back(camera.imageHeight() - 1.0);
  vs.push_back(camera.imageHeight() - 0.5);
  std::vector<Eigen::Vector2d> grid;
  for (double v : vs) {
    for (double u : us) grid.emplace_back(u, v);
  }
  return grid;
}

struct RoundTripResult {
  double max_pixel_error = 0.0;
  double max_sphere_norm_error = 0.0;   // | |liftSphere| - 1 |
  double max_ray_angle = 0.0;           // angle between liftSphere and liftProjective rays (rad)
  int points = 0;
};

// pixel -> liftProjective -> spaceToPlane -> pixel, and liftSphere vs liftProjective.
inline RoundTripResult roundTrip(const Camera& camera, const std::vector<Eigen::Vector2d>& grid) {
  RoundTripResult result;
  for (const Eigen::Vector2d& pixel : grid) {
    Eigen::Vector3d ray;
    Eigen::Vector3d sphere;
    camera.liftProjective(pixel, ray);
    camera.liftSphere(pixel, sphere);
    Eigen::Vector2d reprojected;
    camera.spaceToPlane(ray, reprojected);
    const double error = (reprojected - pixel).norm();
    result.max_pixel_error = std::max(result.max_pixel_error, std::isfinite(error) ? error : 1e300);
    result.max_sphere_norm_error =
        std::max(result.max_sphere_norm_error, std::abs(sphere.norm() - 1.0));
    const double angle = std::atan2(sphere.cross(ray).norm(), sphere.dot(ray));
    result.max_ray_angle = std::max(result.max_ray_angle, std::abs(angle));
    ++result.points;
  }
  return result;
}

// Largest ||J_numeric - J|| / ||J|| over `samples` random points drawn by `sample_point`.
template <typename SamplePoint>
double maxJacobianRelativeError(const Camera& camera, int samples, SamplePoint sample_point) {
  double worst = 0.0;
  for (int i = 0; i < samples; ++i) {
    const Eigen::Vector3d P = sample_point();
    Eigen::Vector2d p;
    Eigen::Matrix<double, 2, 3> J;
    camera.spaceToPlane(P, p, J);
    Eigen::Vector2d p_plain;
    camera.spaceToPlane(P, p_plain);
    EXPECT_LT((p - p_plain).norm(), 1e-12) << "both spaceToPlane overloads must agree";
    Eigen::Matrix<double, 2, 3> J_numeric;
    const double h = 1e-5 * std::max(1.0, P.norm());
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d plus = P;
      Eigen::Vector3d minus = P;
      plus[k] += h;
      minus[k] -= h;
      Eigen::Vector2d p_plus;
      Eigen::Vector2d p_minus;
      camera.spaceToPlane(plus, p_plus);
      camera.spaceToPlane(minus, p_minus);
      J_numeric.col(k) = (p_plus - p_minus) / (2.0 * h);
    }
    worst = std::max(worst, (J_numeric - J).norm() / J.norm());
  }
  return worst;
}

// A YAML file under /tmp holding `body`, removed when the object goes out of scope.
class TempYamlFile {
 public:
  TempYamlFile(const std::string& stem, const std::string& body)
      : path_("/tmp/camera_model_test_" + stem + "_" + std::to_string(std::random_device{}()) +
              ".yaml") {
    std::ofstream(path_) << "%YAML:1.0\n" << body;
  }
  ~TempYamlFile() { std::remove(path_.c_str()); }
  TempYamlFile(const TempYamlFile&) = delete;
  TempYamlFile& operator=(const TempYamlFile&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

inline std::string eurocConfigPath() {
  return std::string(VINS_REPO_DIR) + "/config/euroc/euroc_config.yaml";
}

inline std::string testDataPath(const std::string& file) {
  return std::string(VINS_REPO_DIR) + "/camera_model/test/data/" + file;
}

}  // namespace testing_utils
}  // namespace camera_model
