#include "camera_model/mei_camera.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "camera_model/pinhole_camera.h"
#include "camera_test_utils.h"

namespace camera_model {
namespace {

using testing_utils::imageGrid;

MeiCamera loadCamera() {
  return MeiCamera(
      MeiParameters::fromConfig(ConfigFile(testing_utils::testDataPath("mei_752x480.yaml"))));
}

// The committed file (xi = 0.95) and the same lens with xi = 1 exactly, where the sphere lift's
// (1 - xi^2) term vanishes.
std::vector<MeiCamera> testCameras() {
  MeiParameters unit_xi = loadCamera().parameters();
  unit_xi.xi = 1.0;
  return {loadCamera(), MeiCamera(unit_xi)};
}

TEST(MeiCamera, RoundTripOverWholeImage) {
  for (const MeiCamera& camera : testCameras()) {
    const auto grid = imageGrid(camera, 4.0);
    const auto result = testing_utils::roundTrip(camera, grid);
    double widest_angle = 0.0;
    for (const auto& pixel : grid) {
      Eigen::Vector3d sphere;
      camera.liftSphere(pixel, sphere);
      widest_angle = std::max(widest_angle, std::acos(std::clamp(sphere.z(), -1.0, 1.0)));
    }
    std::printf("  figure: MEI xi=%.2f round-trip max error over %d px (incl. corners, widest ray "
                "%.1f deg) = %.2e px (threshold 1e-6)\n", camera.parameters().xi, result.points,
                widest_angle * 180.0 / M_PI, result.max_pixel_error);
    std::printf("  figure: MEI xi=%.2f | |liftSphere| - 1 | max = %.2e, liftSphere vs "
                "liftProjective angle max = %.2e rad (thresholds 1e-12)\n",
                camera.parameters().xi, result.max_sphere_norm_error, result.max_ray_angle);
    EXPECT_LT(result.max_pixel_error, 1e-6);
    EXPECT_LT(result.max_sphere_norm_error, 1e-12);
    EXPECT_LT(result.max_ray_angle, 1e-12);
  }
}

TEST(MeiCamera, ProjectsRaysBehindTheCamera) {
  // With xi ~ 1 rays beyond 90 deg still land in the image; the round trip must hold there too.
  const MeiCamera camera = loadCamera();
  const Eigen::Vector3d backward_ray(std::sin(1.8), 0.0, std::cos(1.8));  // 103 deg off axis
  Eigen::Vector2d pixel;
  camera.spaceToPlane(backward_ray, pixel);
  Eigen::Vector3d lifted;
  camera.liftSphere(pixel, lifted);
  const double angle = std::acos(std::clamp(lifted.dot(backward_ray), -1.0, 1.0));
  std::printf("  figure: MEI 103 deg ray lifted back, angle error = %.2e rad (threshold 1e-9)\n",
              angle);
  EXPECT_LT(angle, 1e-9);
}

// The pinhole radtan camera with the MEI camera's distortion and f = gamma, c = (u0, v0).
PinholeCamera pinholeWithMeiIntrinsics(const MeiParameters& mei_params) {
  PinholeParameters pinhole_params;
  pinhole_params.image_width = mei_params.image_width;
  pinhole_params.image_height = mei_params.image_height;
  pinhole_params.k1 = mei_params.k1;
  pinhole_params.k2 = mei_params.k2;
  pinhole_params.p1 = mei_params.p1;
  pinhole_params.p2 = mei_params.p2;
  pinhole_params.fx = mei_params.gamma1;
  pinhole_params.fy = mei_params.gamma2;
  pinhole_params.cx = mei_params.u0;
  pinhole_params.cy = mei_params.v0;
  return PinholeCamera(pinhole_params);
}

TEST(MeiCamera, ZeroXiEqualsPinhole) {
  // xi = 0 reduces the unified model to the pinhole radtan model with f = gamma.
  const MeiParameters mei_params = loadCamera().parameters();
  MeiParameters zero_xi = mei_params;
  zero_xi.xi = 0.0;
  const MeiCamera mei(zero_xi);
  const PinholeCamera pinhole = pinholeWithMeiIntrinsics(mei_params);
  double worst_pixel = 0.0;
  double worst_ray = 0.0;
  for (const auto& pixel : imageGrid(mei, 16.0)) {
    Eigen::Vector3d mei_ray;
    Eigen::Vector3d pinhole_ray;
    mei.liftSphere(pixel, mei_ray);
    pinhole.liftSphere(pixel, pinhole_ray);
    worst_ray = std::max(worst_ray, (mei_ray - pinhole_ray).norm());
    Eigen::Vector2d mei_pixel;
    Eigen::Vector2d pinhole_pixel;
    const Eigen::Vector3d point = 3.0 * pinhole_ray;
    mei.spaceToPlane(point, mei_pixel);
    pinhole.spaceToPlane(point, pinhole_pixel);
    worst_pixel = std::max(worst_pixel, (mei_pixel - pinhole_pixel).norm());
  }
  std::printf("  figure: MEI(xi=0) vs PINHOLE max ray diff = %.2e, max pixel diff = %.2e px "
              "(thresholds 1e-12, 1e-9)\n", worst_ray, worst_pixel);
  EXPECT_LT(worst_ray, 1e-12);
  EXPECT_LT(worst_pixel, 1e-9);
}

// Undistorted lenses, pixels worked out by hand: with xi = 1 the model is the stereographic
// projection, r = gamma tan(theta / 2); in general r = gamma sin(theta) / (cos(theta) + xi).
// (For xi > 1 two rays share a pixel; the lift returns the one nearer the axis, as chosen here.)
TEST(MeiCamera, NonZeroXiProjectsKnownRaysWhereWorkedOutByHand) {
  struct Case {
    double xi;
    Eigen::Vector3d point;
    Eigen::Vector2d pixel;
  };
  const double s3 = std::sqrt(3.0);
  const std::vector<Case> cases = {
      {1.0, {1.0, 0.0, 1.0}, {376.0 + 400.0 * (std::sqrt(2.0) - 1.0), 240.0}},  // tan(22.5 deg)
      {1.0, {0.0, 2.0, 0.0}, {376.0, 240.0 + 400.0}},                            // tan(45 deg)
      {0.5, {1.0, 0.0, s3}, {376.0 + 400.0 * 0.5 / (s3 / 2.0 + 0.5), 240.0}},     // 30 deg
      {2.0, {-3.0, 0.0, 0.0}, {376.0 - 400.0 * 0.5, 240.0}},                      // 90 deg
      {2.0, {0.0, s3, 1.0}, {376.0, 240.0 + 400.0 * s3 / 5.0}},                   // 60 deg
  };
  double worst_pixel = 0.0;
  double worst_ray = 0.0;
  for (const Case& c : cases) {
    MeiParameters params;
    params.image_width = 752;
    params.image_height = 480;
    params.xi = c.xi;
    params.gamma1 = params.gamma2 = 400.0;
    params.u0 = 376.0;
    params.v0 = 240.0;
    const MeiCamera camera(params);
    Eigen::Vector2d pixel;
    camera.spaceToPlane(c.point, pixel);
    Eigen::Vector3d ray;
    camera.liftSphere(c.pixel, ray);
    worst_pixel = std::max(worst_pixel, (pixel - c.pixel).norm());
    worst_ray = std::max(worst_ray, (ray - c.point.normalized()).norm());
  }
  std::printf("  figure: MEI xi in {0.5, 1, 2} vs hand-computed pixels: max error %.2e px, lifted "
              "rays %.2e (thresholds 1e-9, 1e-12)\n", worst_pixel, worst_ray);
  EXPECT_LT(worst_pixel, 1e-9);
  EXPECT_LT(worst_ray, 1e-12);
}

// With distortion: by the model's definition, MEI projects P like the pinhole radtan camera
// projects the ray from the shifted centre, (Px, Py, Pz + xi |P|).
TEST(MeiCamera, NonZeroXiWithDistortionEqualsPinholeFromTheShiftedCentre) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> angle(0.0, 1.5);  // up to 86 deg off the axis
  std::uniform_real_distribution<double> azimuth(-M_PI, M_PI);
  double worst = 0.0;
  for (const MeiCamera& camera : testCameras()) {
    const double xi = camera.parameters().xi;
    const PinholeCamera pinhole = pinholeWithMeiIntrinsics(camera.parameters());
    for (int i = 0; i < 500; ++i) {
      const double theta = angle(rng);
      const double phi = azimuth(rng);
      // Keep to the lens's calibrated field (|m| <= 0.6, where the radtan polynomial is monotonic).
      if (std::sin(theta) / (std::cos(theta) + xi) > 0.6) continue;
      const Eigen::Vector3d P = 2.5 * Eigen::Vector3d(std::sin(theta) * std::cos(phi),
                                                      std::sin(theta) * std::sin(phi),
                                                      std::cos(theta));
      Eigen::Vector2d mei_pixel;
      Eigen::Vector2d pinhole_pixel;
      camera.spaceToPlane(P, mei_pixel);
      pinhole.spaceToPlane(Eigen::Vector3d(P.x(), P.y(), P.z() + xi * P.norm()), pinhole_pixel);
      worst = std::max(worst, (mei_pixel - pinhole_pixel).norm());
    }
  }
  std::printf("  figure: MEI (xi 0.95 and 1, distorted) vs pinhole from the shifted centre: max "
              "pixel diff %.2e px (threshold 1e-9)\n", worst);
  EXPECT_LT(worst, 1e-9);
}

TEST(MeiCamera, AnalyticJacobianMatchesNumeric) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> angle(0.0, 1.7);
  std::uniform_real_distribution<double> azimuth(-M_PI, M_PI);
  std::uniform_real_distribution<double> distance(0.5, 20.0);
  for (const MeiCamera& camera : testCameras()) {
    const double worst = testing_utils::maxJacobianRelativeError(camera, 500, [&] {
      const double theta = angle(rng);
      const double phi = azimuth(rng);
      const double d = distance(rng);
      return Eigen::Vector3d(d * std::sin(theta) * std::cos(phi),
                             d * std::sin(theta) * std::sin(phi), d * std::cos(theta));
    });
    std::printf("  figure: MEI xi=%.2f spaceToPlane Jacobian max rel. error (analytic vs central "
                "differences, 500 points) = %.2e (threshold 1e-6)\n", camera.parameters().xi,
                worst);
    EXPECT_LT(worst, 1e-6);
  }
}

TEST(MeiCamera, UndistToPlaneMatchesSpaceToPlane) {
  const MeiCamera camera = loadCamera();
  Eigen::Vector2d from_normalized;
  Eigen::Vector2d from_space;
  camera.undistToPlane(Eigen::Vector2d(0.4, -0.3), from_normalized);
  camera.spaceToPlane(Eigen::Vector3d(0.8, -0.6, 2.0), from_space);
  const double diff = (from_normalized - from_space).norm();
  std::printf("  figure: MEI undistToPlane vs spaceToPlane diff = %.2e px (threshold 1e-12)\n",
              diff);
  EXPECT_LT(diff, 1e-12);
}

TEST(MeiCamera, InvalidParametersNameTheKey) {
  MeiParameters params = loadCamera().parameters();
  params.xi = -0.5;
  try {
    MeiCamera camera(params);
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    std::printf("  error: %s\n", e.what());
    EXPECT_NE(std::string(e.what()).find("'mirror_parameters.xi'"), std::string::npos);
  }
  params = loadCamera().parameters();
  params.gamma1 = 0.0;
  EXPECT_THROW(MeiCamera camera(params), ConfigError);
}

TEST(MeiCamera, PixelOutsideModelDiscDoesNotCrash) {
  // xi > 1 has an image disc; pixels beyond it are clamped to its rim, still a unit vector.
  MeiParameters params = loadCamera().parameters();
  params.xi = 1.8;
  const MeiCamera camera(params);
  Eigen::Vector3d sphere;
  camera.liftSphere(Eigen::Vector2d(-5000.0, -5000.0), sphere);
  EXPECT_TRUE(sphere.allFinite());
  EXPECT_NEAR(sphere.norm(), 1.0, 1e-12);
}

}  // namespace
}  // namespace camera_model
