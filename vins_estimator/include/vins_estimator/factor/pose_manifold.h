// Manifold of the 7-dim pose block [p(3), q(4: x y z w)], tangent [dp(3), dtheta(3)]:
//   x (+) d = [p + dp, q (x) Exp(dtheta)]        (rotation perturbed on the right, body frame)
//   y (-) x = [p_y - p_x, Log(q_x^-1 (x) q_y)]   (exact inverse of (+))
//
// Jacobian convention (the original design): every factor of this package fills its 7 "ambient"
// Jacobian columns of a pose block with the 6 derivatives w.r.t. the TANGENT perturbation
// [dp, dtheta] and a zero 7th column, and PlusJacobian is the constant [I6; 0]. Ceres forms
// J_ambient * PlusJacobian, which is then exactly the tangent Jacobian. Consequently a pose block
// with this manifold must only be used with factors that follow the same convention (not with
// Ceres' automatic or numeric differentiation over the raw quaternion). MinusJacobian = [I6 0]
// keeps MinusJacobian * PlusJacobian = I.
#pragma once

#include "vins_estimator/state_layout.h"

#include <ceres/manifold.h>

#include <Eigen/Core>

namespace vins_estimator {

class PoseManifold : public ceres::Manifold {
 public:
  int AmbientSize() const override { return kPoseSize; }
  int TangentSize() const override { return kPoseTangentSize; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;

  // d((x (+) d) (-) x0)/dd at d = 0, for a pose x and a reference x0 (block diag(I, Jr^-1(phi)),
  // phi the rotation part of x (-) x0). Used where a residual is a function of x (-) x0.
  static Eigen::Matrix<double, kPoseTangentSize, kPoseTangentSize> minusTangentJacobian(
      const double* x, const double* x0);
};

}  // namespace vins_estimator
