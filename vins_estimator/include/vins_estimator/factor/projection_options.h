// Options shared by the visual factors: which residual, and its weighting.
#pragma once

#include "vins_estimator/factor/lens_resolution.h"

#include <Eigen/Core>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

namespace vins_estimator {

enum class ProjectionResidual {
  kUnitSphere,       // paper eq. (17): bearing difference in the tangent plane of the observation
  kNormalizedPlane,  // difference of (x/z, y/z) on the normalized image plane
};

struct ProjectionOptions {
  ProjectionResidual residual = ProjectionResidual::kUnitSphere;
  double focal_length = 460.0;  // virtual focal length (px) turning normalized units into pixels
  double pixel_sigma = 1.5;     // observation noise (px)

  // Both residuals are in normalized units (radians on the sphere), so their information is
  // (focal_length / pixel_sigma)^2 I: sqrt_info = focal_length / 1.5 * I as in the original.
  double sqrtInformation() const { return focal_length / pixel_sigma; }

  // Optional: weight each residual by how the lens resolves its ray (lens_resolution.h);
  // null = the uniform weight above, the original's.
  std::shared_ptr<const LensResolution> lens;

  // Square-root information (2x2) of the residual observed at `ray` (as the tracker publishes
  // it): the unit-sphere residual's local coordinates there are the rows of `tangent_basis`,
  // the normalized-plane residual's x and y (the basis is then ignored).
  // `unit_ray_jacobian`: the lens' LensResolution::unitRayJacobian(ray) if computed before.
  Eigen::Matrix2d sqrtInformationAt(
      const Eigen::Vector3d& ray, const Eigen::Matrix<double, 2, 3>& tangent_basis,
      const Eigen::Matrix<double, 2, 3>* unit_ray_jacobian = nullptr) const {
    if (lens == nullptr) return sqrtInformation() * Eigen::Matrix2d::Identity();
    const Eigen::Matrix<double, 2, 3> J =
        unit_ray_jacobian != nullptr ? *unit_ray_jacobian : lens->unitRayJacobian(ray);
    if (residual == ProjectionResidual::kNormalizedPlane) {
      return sqrtInformation() * LensResolution::relativeJacobian(
                                     J, ray, Eigen::Matrix<double, 2, 3>::Identity());
    }
    return sqrtInformation() * LensResolution::relativeJacobian(J, ray.normalized(), tangent_basis);
  }

  void validate() const {
    if (!(focal_length > 0.0) || !std::isfinite(focal_length) || !(pixel_sigma > 0.0) ||
        !std::isfinite(pixel_sigma)) {
      throw std::invalid_argument("ProjectionOptions: focal_length (" +
                                  std::to_string(focal_length) + ") and pixel_sigma (" +
                                  std::to_string(pixel_sigma) + ") must be finite and > 0");
    }
  }
};

}  // namespace vins_estimator
