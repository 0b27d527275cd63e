// LensResolution: the lens' pixel Jacobian at a ray relative to its axis, against the closed
// forms of distortion-free pinhole, equidistant (Kannala-Brandt) and MEI (xi = 1) lenses, and
// against central differences of the camera model on a distorted lens.
#include "vins_estimator/factor/lens_resolution.h"

#include "vins_estimator/factor/projection_options.h"

#include <camera_model/kannala_brandt_camera.h>
#include <camera_model/mei_camera.h>
#include <camera_model/pinhole_camera.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>

namespace vins_estimator {
namespace {

using Matrix23 = Eigen::Matrix<double, 2, 3>;

std::shared_ptr<const camera_model::Camera> pinhole(double k1 = 0.0) {
  camera_model::PinholeParameters p;
  p.image_width = 752;
  p.image_height = 480;
  p.fx = p.fy = 460.0;
  p.cx = 376.0;
  p.cy = 240.0;
  p.k1 = k1;
  return std::make_shared<camera_model::PinholeCamera>(p);
}

std::shared_ptr<const camera_model::Camera> equidistant(double k2 = 0.0) {
  camera_model::KannalaBrandtParameters p;
  p.image_width = p.image_height = 512;
  p.mu = p.mv = 191.0;
  p.u0 = p.v0 = 256.0;
  p.k2 = k2;
  return std::make_shared<camera_model::KannalaBrandtCamera>(p);
}

std::shared_ptr<const camera_model::Camera> stereographic() {
  camera_model::MeiParameters p;
  p.image_width = 752;
  p.image_height = 480;
  p.xi = 1.0;
  p.gamma1 = p.gamma2 = 400.0;
  p.u0 = 376.0;
  p.v0 = 240.0;
  return std::make_shared<camera_model::MeiCamera>(p);
}

// A unit ray theta off the axis at azimuth phi, and its tangent basis: row 0 along the radius
// (increasing theta), row 1 across it (increasing phi).
struct RadialRay {
  Eigen::Vector3d ray;
  Matrix23 basis;
};
RadialRay radialRay(double theta, double phi) {
  RadialRay r;
  r.ray << std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta);
  r.basis.row(0) << std::cos(theta) * std::cos(phi), std::cos(theta) * std::sin(phi),
      -std::sin(theta);
  r.basis.row(1) << -std::sin(phi), std::cos(phi), 0.0;
  return r;
}

// Singular values of the relative Jacobian along / across the radius.
Eigen::Vector2d radialAndTangential(const LensResolution& lens, double theta, double phi) {
  const RadialRay r = radialRay(theta, phi);
  const Eigen::Matrix2d J = lens.relativeJacobian(r.ray, r.basis);
  return Eigen::Vector2d(J.col(0).norm(), J.col(1).norm());
}

TEST(LensResolution, MatchesTheClosedFormsOfThreeLenses) {
  const double theta = 60.0 * M_PI / 180.0, phi = 0.7;
  // Pinhole: the image plane stretches a ray's neighbourhood 1 / cos^2 along the radius and
  // 1 / cos across it.
  const Eigen::Vector2d p = radialAndTangential(LensResolution(pinhole()), theta, phi);
  EXPECT_NEAR(p(0), 1.0 / std::pow(std::cos(theta), 2), 1e-9);
  EXPECT_NEAR(p(1), 1.0 / std::cos(theta), 1e-9);
  // Equidistant: r = f theta: uniform along the radius, theta / sin(theta) across.
  const Eigen::Vector2d e = radialAndTangential(LensResolution(equidistant()), theta, phi);
  EXPECT_NEAR(e(0), 1.0, 1e-9);
  EXPECT_NEAR(e(1), theta / std::sin(theta), 1e-9);
  // MEI with xi = 1 (stereographic, conformal): 1 / cos^2(theta / 2) both ways.
  const Eigen::Vector2d m = radialAndTangential(LensResolution(stereographic()), theta, phi);
  EXPECT_NEAR(m(0), 1.0 / std::pow(std::cos(theta / 2.0), 2), 1e-9);
  EXPECT_NEAR(m(1), m(0), 1e-9);
  std::printf("  figure: 60 deg off the axis, along / across the radius: pinhole %.3f / %.3f, "
              "equidistant %.3f / %.3f, MEI xi = 1 %.3f / %.3f\n",
              p(0), p(1), e(0), e(1), m(0), m(1));
}

TEST(LensResolution, IsTheIdentityAtTheAxisAndFollowsTheModelElsewhere) {
  const LensResolution lens(equidistant(0.05));
  EXPECT_NEAR(lens.axisFocalLength(), 191.0, 1e-9);
  const Matrix23 plane_basis = Matrix23::Identity();
  EXPECT_LT((lens.relativeJacobian(Eigen::Vector3d::UnitZ(), plane_basis) -
             Eigen::Matrix2d::Identity()).norm(), 1e-12);
  // Elsewhere: d pixel / d step along the basis, by central differences of the model.
  const auto camera = equidistant(0.05);
  for (const double theta_deg : {20.0, 45.0, 70.0, 85.0}) {
    const RadialRay r = radialRay(theta_deg * M_PI / 180.0, -2.1);
    const Eigen::Matrix2d J = lens.relativeJacobian(r.ray, r.basis);
    for (int k = 0; k < 2; ++k) {
      const double h = 1e-6;
      Eigen::Vector2d plus, minus;
      camera->spaceToPlane(r.ray + h * r.basis.row(k).transpose(), plus);
      camera->spaceToPlane(r.ray - h * r.basis.row(k).transpose(), minus);
      const Eigen::Vector2d numeric = (plus - minus) / (2.0 * h) / 191.0;
      EXPECT_LT((J.col(k) - numeric).norm(), 1e-6) << theta_deg << " deg, column " << k;
    }
  }
}

// The normalized-plane residual takes the Jacobian at (x, y, 1), the sphere's at the unit ray:
// one unitRayJacobian per observation serves both (the pixel depends on the direction only).
TEST(LensResolution, OneJacobianPerRayServesBothResiduals) {
  const auto camera = stereographic();
  const LensResolution lens(camera);
  const Eigen::Vector3d plane_point(1.3, -0.6, 1.0);
  const Eigen::Matrix<double, 2, 3> unit = lens.unitRayJacobian(plane_point);
  const Matrix23 plane_basis = Matrix23::Identity();
  const Eigen::Matrix2d from_unit = LensResolution::relativeJacobian(unit, plane_point, plane_basis);
  for (int k = 0; k < 2; ++k) {
    const double h = 1e-6;
    Eigen::Vector2d plus, minus;
    camera->spaceToPlane(plane_point + h * plane_basis.row(k).transpose(), plus);
    camera->spaceToPlane(plane_point - h * plane_basis.row(k).transpose(), minus);
    const Eigen::Vector2d numeric = (plus - minus) / (2.0 * h) / lens.axisFocalLength();
    EXPECT_LT((from_unit.col(k) - numeric).norm(), 1e-6) << "column " << k;
  }
  EXPECT_LT((from_unit - lens.relativeJacobian(plane_point, plane_basis)).norm(), 1e-15);
}

TEST(LensResolution, RefusesNoLensAndFallsBackWhereTheModelCannotProject) {
  EXPECT_THROW(LensResolution(nullptr), std::invalid_argument);
  const LensResolution lens(pinhole());
  // On a pinhole's image plane (90 deg) and just short of it the Jacobian is unbounded: the
  // uniform weight.
  for (const double theta_deg : {90.0, 89.0}) {
    const RadialRay edge = radialRay(theta_deg * M_PI / 180.0, 0.3);
    const Eigen::Matrix2d J = lens.relativeJacobian(edge.ray, edge.basis);
    EXPECT_LT((J - Eigen::Matrix2d::Identity()).norm(), 1e-12) << theta_deg << " deg";
  }
  const RadialRay inside = radialRay(80.0 * M_PI / 180.0, 0.3);
  EXPECT_GT(lens.relativeJacobian(inside.ray, inside.basis).norm(), 30.0);
}

TEST(LensResolution, ProjectionOptionsScaleItByTheUniformWeight) {
  ProjectionOptions options;
  const RadialRay r = radialRay(50.0 * M_PI / 180.0, 1.2);
  // Without a lens: the original's uniform weight.
  EXPECT_LT((options.sqrtInformationAt(r.ray, r.basis) -
             options.sqrtInformation() * Eigen::Matrix2d::Identity()).norm(), 1e-12);
  options.lens = std::make_shared<const LensResolution>(equidistant());
  const Eigen::Matrix2d weighted = options.sqrtInformationAt(3.0 * r.ray, r.basis);
  EXPECT_LT((weighted - options.sqrtInformation() *
                            options.lens->relativeJacobian(r.ray, r.basis)).norm(), 1e-9)
      << "the unit-sphere residual takes the Jacobian at the unit ray";
}

}  // namespace
}  // namespace vins_estimator
