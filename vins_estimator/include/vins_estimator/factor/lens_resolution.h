// How finely a lens resolves bearings at each ray, relative to its optical axis: the per-ray
// weighting of the visual residuals (paper eq. 17 weights every residual as one virtual pinhole
// of focal_length px would see it).
//
// The tracker's error is isotropic in the image's own pixels, so a bearing residual r with local
// coordinates at the observed ray has the information J^T J / sigma_px^2, J = d pixel / d r.
// On a pinhole that is near the uniform weight; a fisheye lens resolves a ray 70 deg off its
// axis differently along and across the radius (Kannala-Brandt equidistant: up to 1.3x finer
// across; MEI xi = 1: 1.5x finer both ways). relativeJacobian() is J divided by the lens' focal
// length at the axis, so the weight at the axis stays the original's and only its variation
// over the image follows the lens.
#pragma once

#include <Eigen/Core>
#include <memory>

namespace camera_model {
class Camera;
}

namespace vins_estimator {

class LensResolution {
 public:
  // Throws std::invalid_argument when `lens` is null or has no regular Jacobian at its axis.
  explicit LensResolution(std::shared_ptr<const camera_model::Camera> lens);

  using Matrix23 = Eigen::Matrix<double, 2, 3>;

  // d pixel / d point (2x3) at the unit point along `ray`, over the axis' focal length: what
  // relativeJacobian() needs of the lens, computed once per observation (FeatureObservation).
  // Not finite where the model cannot project the ray.
  Matrix23 unitRayJacobian(const Eigen::Vector3d& ray) const;

  // J / f_axis (2x2) for a residual whose local coordinates at camera-frame point `point` are
  // the rows of `basis` (a step s moves the point by basis^T s), from the lens' unitRayJacobian
  // at that point (the pixel depends on the direction only: J(point) = J(unit) / |point|).
  // Identity where the lens has no finite Jacobian or stretches the ray over 100x its axis'
  // (at or beyond its field of view).
  static Eigen::Matrix2d relativeJacobian(const Matrix23& unit_ray_jacobian,
                                          const Eigen::Vector3d& point, const Matrix23& basis);
  Eigen::Matrix2d relativeJacobian(const Eigen::Vector3d& point, const Matrix23& basis) const {
    return relativeJacobian(unitRayJacobian(point), point, basis);
  }

  double axisFocalLength() const { return axis_focal_length_; }

 private:
  std::shared_ptr<const camera_model::Camera> lens_;
  double axis_focal_length_ = 0.0;  // sqrt |det J| at the optical axis (px per radian)
};

}  // namespace vins_estimator
