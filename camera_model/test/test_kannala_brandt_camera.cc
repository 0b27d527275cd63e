#include "camera_model/kannala_brandt_camera.h"

#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <random>

#include "camera_test_utils.h"

namespace camera_model {
namespace {

using testing_utils::imageGrid;
using testing_utils::testDataPath;

// The two committed fisheye files: > 90 deg at the corners, and a ~150 deg wide-angle lens.
const char* kCameraFiles[] = {"kannala_brandt_512x512.yaml", "kannala_brandt_752x480.yaml"};

KannalaBrandtCamera loadCamera(const std::string& file) {
  return KannalaBrandtCamera(KannalaBrandtParameters::fromConfig(ConfigFile(testDataPath(file))));
}

cv::Matx33d cameraMatrix(const KannalaBrandtParameters& p) {
  return cv::Matx33d(p.mu, 0, p.u0, 0, p.mv, p.v0, 0, 0, 1);
}

// OpenCV's fisheye k1..k4 are our k2..k5.
cv::Vec4d fisheyeCoefficients(const KannalaBrandtParameters& p) {
  return cv::Vec4d(p.k2, p.k3, p.k4, p.k5);
}

TEST(KannalaBrandtCamera, RoundTripOverWholeImage) {
  for (const char* file : kCameraFiles) {
    const KannalaBrandtCamera camera = loadCamera(file);
    const auto result = testing_utils::roundTrip(camera, imageGrid(camera, 4.0));
    double widest_angle = 0.0;
    for (const auto& pixel : imageGrid(camera, 4.0)) {
      Eigen::Vector3d sphere;
      camera.liftSphere(pixel, sphere);
      widest_angle = std::max(widest_angle, std::acos(std::clamp(sphere.z(), -1.0, 1.0)));
    }
    std::printf("  figure: %s round-trip max error over %d px (incl. corners, widest ray %.1f deg) "
                "= %.2e px (threshold 1e-6)\n",
                file, result.points, widest_angle * 180.0 / M_PI, result.max_pixel_error);
    std::printf("  figure: %s | |liftSphere| - 1 | max = %.2e, liftSphere vs liftProjective angle "
                "max = %.2e rad (thresholds 1e-12)\n",
                file, result.max_sphere_norm_error, result.max_ray_angle);
    EXPECT_LT(result.max_pixel_error, 1e-6) << file;
    EXPECT_LT(result.max_sphere_norm_error, 1e-12) << file;
    EXPECT_LT(result.max_ray_angle, 1e-12) << file;
  }
}

TEST(KannalaBrandtCamera, LiftProjectiveHasUnitDepthInFront) {
  const KannalaBrandtCamera camera = loadCamera("kannala_brandt_752x480.yaml");
  Eigen::Vector3d ray;
  camera.liftProjective(Eigen::Vector2d(100.0, 50.0), ray);
  EXPECT_DOUBLE_EQ(ray.z(), 1.0);
  // The principal point is the optical axis.
  camera.liftProjective(Eigen::Vector2d(camera.parameters().u0, camera.parameters().v0), ray);
  EXPECT_NEAR(ray.head<2>().norm(), 0.0, 1e-15);
}

// Grid pixels whose rays are < 1.3 rad off axis: OpenCV's fisheye functions work on x/z and
// clamp theta_d at pi/2, so they cannot represent wider rays.
std::vector<Eigen::Vector2d> pixelsOpenCvCanUndistort(const KannalaBrandtCamera& camera) {
  std::vector<Eigen::Vector2d> pixels;
  for (const auto& pixel : imageGrid(camera, 8.0)) {
    Eigen::Vector3d sphere;
    camera.liftSphere(pixel, sphere);
    if (std::acos(sphere.z()) < 1.3) pixels.push_back(pixel);
  }
  return pixels;
}

TEST(KannalaBrandtCamera, LiftProjectiveAgreesWithOpenCvFisheyeUndistortPoints) {
  for (const char* file : kCameraFiles) {
    const KannalaBrandtCamera camera = loadCamera(file);
    const KannalaBrandtParameters& p = camera.parameters();
    const auto pixels = pixelsOpenCvCanUndistort(camera);
    std::vector<cv::Point2d> distorted;
    for (const auto& pixel : pixels) distorted.emplace_back(pixel.x(), pixel.y());
    std::vector<cv::Point2d> undistorted;
    cv::fisheye::undistortPoints(
        distorted, undistorted, cameraMatrix(p), fisheyeCoefficients(p), cv::noArray(),
        cv::noArray(),
        cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 1000, 1e-15));
    double worst = 0.0;
    for (size_t i = 0; i < pixels.size(); ++i) {
      Eigen::Vector3d ray;
      camera.liftProjective(pixels[i], ray);
      worst = std::max(worst, std::hypot((ray.x() - undistorted[i].x) * p.mu,
                                         (ray.y() - undistorted[i].y) * p.mv));
    }
    std::printf("  figure: %s liftProjective vs cv::fisheye::undistortPoints max diff over %zu px "
                "(rays < 1.3 rad) = %.2e px (threshold 1e-4)\n", file, pixels.size(), worst);
    EXPECT_GT(pixels.size(), 1000u);
    EXPECT_LT(worst, 1e-4) << file;
  }
}

TEST(KannalaBrandtCamera, SpaceToPlaneAgreesWithOpenCvFisheyeProjectPoints) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> angle(0.0, 1.5);  // up to 86 deg off axis
  std::uniform_real_distribution<double> azimuth(-M_PI, M_PI);
  std::uniform_real_distribution<double> distance(0.2, 40.0);
  for (const char* file : kCameraFiles) {
    const KannalaBrandtCamera camera = loadCamera(file);
    const KannalaBrandtParameters& p = camera.parameters();
    std::vector<cv::Point3d> points;
    for (int i = 0; i < 2000; ++i) {
      const double theta = angle(rng);
      const double phi = azimuth(rng);
      const double d = distance(rng);
      points.emplace_back(d * std::sin(theta) * std::cos(phi), d * std::sin(theta) * std::sin(phi),
                          d * std::cos(theta));
    }
    std::vector<cv::Point2d> projected;
    cv::fisheye::projectPoints(points, projected, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0),
                               cameraMatrix(p), fisheyeCoefficients(p));
    double worst = 0.0;
    for (size_t i = 0; i < points.size(); ++i) {
      Eigen::Vector2d pixel;
      camera.spaceToPlane(Eigen::Vector3d(points[i].x, points[i].y, points[i].z), pixel);
      worst = std::max(worst, std::hypot(pixel.x() - projected[i].x, pixel.y() - projected[i].y));
    }
    std::printf("  figure: %s spaceToPlane vs cv::fisheye::projectPoints max diff over %zu points "
                "= %.2e px (threshold 1e-4)\n", file, points.size(), worst);
    EXPECT_LT(worst, 1e-4) << file;
  }
}

TEST(KannalaBrandtCamera, AnalyticJacobianMatchesNumeric) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(0.01, 1.7);  // includes rays behind 90 deg
  std::uniform_real_distribution<double> azimuth(-M_PI, M_PI);
  std::uniform_real_distribution<double> distance(0.5, 20.0);
  for (const char* file : kCameraFiles) {
    const KannalaBrandtCamera camera = loadCamera(file);
    const double worst = testing_utils::maxJacobianRelativeError(camera, 500, [&] {
      const double theta = angle(rng);
      const double phi = azimuth(rng);
      const double d = distance(rng);
      return Eigen::Vector3d(d * std::sin(theta) * std::cos(phi),
                             d * std::sin(theta) * std::sin(phi), d * std::cos(theta));
    });
    std::printf("  figure: %s spaceToPlane Jacobian max rel. error (analytic vs central "
                "differences, 500 points) = %.2e (threshold 1e-6)\n", file, worst);
    EXPECT_LT(worst, 1e-6) << file;
  }
}

TEST(KannalaBrandtCamera, JacobianOnOpticalAxisIsFinite) {
  const KannalaBrandtCamera camera = loadCamera("kannala_brandt_752x480.yaml");
  const double worst = testing_utils::maxJacobianRelativeError(
      camera, 1, [] { return Eigen::Vector3d(0.0, 0.0, 2.0); });
  std::printf("  figure: on-axis Jacobian rel. error = %.2e (threshold 1e-6)\n", worst);
  EXPECT_LT(worst, 1e-6);
}

TEST(KannalaBrandtCamera, InvalidParametersNameTheKey) {
  KannalaBrandtParameters params = loadCamera("kannala_brandt_752x480.yaml").parameters();
  params.mv = 0.0;
  try {
    KannalaBrandtCamera camera(params);
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    std::printf("  error: %s\n", e.what());
    EXPECT_NE(std::string(e.what()).find("'projection_parameters.mv'"), std::string::npos);
  }
  params = loadCamera("kannala_brandt_752x480.yaml").parameters();
  params.k4 = std::numeric_limits<double>::infinity();
  EXPECT_THROW(KannalaBrandtCamera camera(params), ConfigError);
}

}  // namespace
}  // namespace camera_model
