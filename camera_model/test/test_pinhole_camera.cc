#include "camera_model/pinhole_camera.h"

#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <random>

#include "camera_test_utils.h"

namespace camera_model {
namespace {

using testing_utils::imageGrid;

PinholeCamera eurocCamera() {
  return PinholeCamera(PinholeParameters::fromConfig(ConfigFile(testing_utils::eurocConfigPath())));
}

cv::Mat cameraMatrix(const PinholeParameters& p) {
  return (cv::Mat_<double>(3, 3) << p.fx, 0, p.cx, 0, p.fy, p.cy, 0, 0, 1);
}

cv::Mat distortionCoefficients(const PinholeParameters& p) {
  return (cv::Mat_<double>(1, 4) << p.k1, p.k2, p.p1, p.p2);
}

TEST(PinholeCamera, RoundTripOverWholeEurocImage) {
  const PinholeCamera camera = eurocCamera();
  const auto grid = imageGrid(camera, 4.0);
  const auto result = testing_utils::roundTrip(camera, grid);
  std::printf("  figure: EuRoC pinhole round-trip max error over %d px (incl. corners) = %.2e px "
              "(threshold 1e-6)\n", result.points, result.max_pixel_error);
  std::printf("  figure: EuRoC pinhole | |liftSphere| - 1 | max = %.2e (threshold 1e-12)\n",
              result.max_sphere_norm_error);
  std::printf("  figure: EuRoC pinhole liftSphere vs liftProjective ray angle max = %.2e rad "
              "(threshold 1e-12)\n", result.max_ray_angle);
  EXPECT_LT(result.max_pixel_error, 1e-6);
  EXPECT_LT(result.max_sphere_norm_error, 1e-12);
  EXPECT_LT(result.max_ray_angle, 1e-12);
}

TEST(PinholeCamera, UndistortionConvergesToMachinePrecisionInCorners) {
  // The brief's bar: the iterative undistortion converges < 1e-9 everywhere, corners included.
  const PinholeCamera camera = eurocCamera();
  const PinholeParameters& p = camera.parameters();
  const RadialTangentialDistortion distortion(p.k1, p.k2, p.p1, p.p2);
  double worst = 0.0;
  for (const Eigen::Vector2d& pixel : imageGrid(camera, 2.0)) {
    const Eigen::Vector2d m_distorted((pixel.x() - p.cx) / p.fx, (pixel.y() - p.cy) / p.fy);
    const Eigen::Vector2d m = distortion.undistort(m_distorted);
    worst = std::max(worst, (distortion.distort(m) - m_distorted).norm());
  }
  std::printf("  figure: EuRoC radtan undistortion residual max (normalized units) = %.2e "
              "(threshold 1e-9)\n", worst);
  EXPECT_LT(worst, 1e-9);
}

TEST(PinholeCamera, LiftProjectiveAgreesWithOpenCvUndistortPoints) {
  const PinholeCamera camera = eurocCamera();
  const PinholeParameters& p = camera.parameters();
  const auto grid = imageGrid(camera, 8.0);
  std::vector<cv::Point2d> distorted;
  for (const auto& pixel : grid) distorted.emplace_back(pixel.x(), pixel.y());
  std::vector<cv::Point2d> undistorted;
  cv::undistortPoints(distorted, undistorted, cameraMatrix(p), distortionCoefficients(p),
                      cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 5000,
                                       1e-14));
  double worst = 0.0;
  for (size_t i = 0; i < grid.size(); ++i) {
    Eigen::Vector3d ray;
    camera.liftProjective(grid[i], ray);
    const double du = (ray.x() - undistorted[i].x) * p.fx;
    const double dv = (ray.y() - undistorted[i].y) * p.fy;
    worst = std::max(worst, std::hypot(du, dv));
  }
  std::printf("  figure: liftProjective vs cv::undistortPoints max diff over %zu px = %.2e px "
              "(threshold 1e-4)\n", grid.size(), worst);
  EXPECT_LT(worst, 1e-4);
}

TEST(PinholeCamera, SpaceToPlaneAgreesWithOpenCvProjectPoints) {
  const PinholeCamera camera = eurocCamera();
  const PinholeParameters& p = camera.parameters();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> normalized(-1.2, 1.2);
  std::uniform_real_distribution<double> depth(0.3, 30.0);
  std::vector<cv::Point3d> points;
  for (int i = 0; i < 2000; ++i) {
    const double z = depth(rng);
    points.emplace_back(normalized(rng) * z, normalized(rng) * 0.8 * z, z);
  }
  std::vector<cv::Point2d> projected;
  cv::projectPoints(points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), cameraMatrix(p),
                    distortionCoefficients(p), projected);
  double worst = 0.0;
  for (size_t i = 0; i < points.size(); ++i) {
    Eigen::Vector2d pixel;
    camera.spaceToPlane(Eigen::Vector3d(points[i].x, points[i].y, points[i].z), pixel);
    worst = std::max(worst, std::hypot(pixel.x() - projected[i].x, pixel.y() - projected[i].y));
  }
  std::printf("  figure: spaceToPlane vs cv::projectPoints max diff over %zu points = %.2e px "
              "(threshold 1e-4)\n", points.size(), worst);
  EXPECT_LT(worst, 1e-4);
}

TEST(PinholeCamera, AnalyticJacobianMatchesNumeric) {
  const PinholeCamera camera = eurocCamera();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> normalized(-1.0, 1.0);
  std::uniform_real_distribution<double> depth(0.5, 20.0);
  const double worst = testing_utils::maxJacobianRelativeError(camera, 500, [&] {
    const double z = depth(rng);
    return Eigen::Vector3d(normalized(rng) * z, normalized(rng) * 0.7 * z, z);
  });
  std::printf("  figure: pinhole spaceToPlane Jacobian max rel. error (analytic vs central "
              "differences, 500 points) = %.2e (threshold 1e-6)\n", worst);
  EXPECT_LT(worst, 1e-6);
}

TEST(PinholeCamera, UndistToPlaneIsSpaceToPlaneOfNormalizedPoint) {
  const PinholeCamera camera = eurocCamera();
  Eigen::Vector2d from_normalized;
  Eigen::Vector2d from_space;
  camera.undistToPlane(Eigen::Vector2d(0.3, -0.2), from_normalized);
  camera.spaceToPlane(Eigen::Vector3d(0.6, -0.4, 2.0), from_space);
  const double diff = (from_normalized - from_space).norm();
  std::printf("  figure: undistToPlane vs spaceToPlane diff = %.2e px (threshold 1e-12)\n", diff);
  EXPECT_LT(diff, 1e-12);
  // The principal point maps to the optical axis.
  Eigen::Vector3d axis;
  camera.liftProjective(Eigen::Vector2d(camera.parameters().cx, camera.parameters().cy), axis);
  EXPECT_NEAR(axis.head<2>().norm(), 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(axis.z(), 1.0);
}

TEST(PinholeCamera, InvalidParametersNameTheKey) {
  PinholeParameters params = eurocCamera().parameters();
  params.fy = -1.0;
  try {
    PinholeCamera camera(params);
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    std::printf("  error: %s\n", e.what());
    EXPECT_NE(std::string(e.what()).find("'projection_parameters.fy'"), std::string::npos);
  }
  params = eurocCamera().parameters();
  params.k1 = std::nan("");
  EXPECT_THROW(PinholeCamera camera(params), ConfigError);
  params = eurocCamera().parameters();
  params.image_width = 0;
  EXPECT_THROW(PinholeCamera camera(params), ConfigError);
}

TEST(PinholeCamera, NonFiniteInputDoesNotCrash) {
  const PinholeCamera camera = eurocCamera();
  Eigen::Vector3d ray;
  camera.liftProjective(Eigen::Vector2d(std::nan(""), 10.0), ray);
  EXPECT_FALSE(ray.allFinite());
  // Far outside the image (beyond the fold of the polynomial): finite answer, no hang.
  camera.liftProjective(Eigen::Vector2d(-1e6, 1e6), ray);
  EXPECT_TRUE(ray.allFinite());
}

}  // namespace
}  // namespace camera_model
