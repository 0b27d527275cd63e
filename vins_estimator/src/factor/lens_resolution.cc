#include "vins_estimator/factor/lens_resolution.h"

#include <camera_model/camera.h>

#include <Eigen/LU>

#include <cmath>
#include <stdexcept>

namespace vins_estimator {

namespace {

// Beyond this the ray is at the edge of what the model can image (a pinhole 84 deg off its
// axis): no lens resolves a tracked feature there, so the uniform weight is kept.
constexpr double kMaxRelativeStretch = 100.0;

// d pixel / d point (2x3) at `point`; non-finite when the lens cannot project it.
Eigen::Matrix<double, 2, 3> pixelJacobian(const camera_model::Camera& lens,
                                          const Eigen::Vector3d& point) {
  Eigen::Vector2d pixel;
  Eigen::Matrix<double, 2, 3> jacobian;
  lens.spaceToPlane(point, pixel, jacobian);
  return jacobian;
}

}  // namespace

LensResolution::LensResolution(std::shared_ptr<const camera_model::Camera> lens)
    : lens_(std::move(lens)) {
  if (lens_ == nullptr) throw std::invalid_argument("LensResolution: no camera model");
  // At the unit point on the axis, d pixel / d(x, y) is the focal lengths (and distortion's
  // first-order terms).
  const Eigen::Matrix<double, 2, 3> axis = pixelJacobian(*lens_, Eigen::Vector3d::UnitZ());
  const double det = axis.leftCols<2>().determinant();
  if (!std::isfinite(det) || !(std::abs(det) > 0.0)) {
    throw std::invalid_argument("LensResolution: the camera model's Jacobian at its axis is "
                                "singular");
  }
  axis_focal_length_ = std::sqrt(std::abs(det));
}

LensResolution::Matrix23 LensResolution::unitRayJacobian(const Eigen::Vector3d& ray) const {
  return pixelJacobian(*lens_, ray.normalized()) / axis_focal_length_;
}

Eigen::Matrix2d LensResolution::relativeJacobian(const Matrix23& unit_ray_jacobian,
                                                 const Eigen::Vector3d& point,
                                                 const Matrix23& basis) {
  const Eigen::Matrix2d J = unit_ray_jacobian * basis.transpose() / point.norm();
  if (!J.allFinite() || !(J.norm() <= kMaxRelativeStretch)) return Eigen::Matrix2d::Identity();
  return J;
}

}  // namespace vins_estimator
