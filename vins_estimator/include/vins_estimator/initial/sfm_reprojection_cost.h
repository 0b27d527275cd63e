// Residual and rotation parameterization of the vision-only SfM bundle adjustment.
//
// Parameter blocks: the camera orientation q_lc (4: Eigen order x y z w) and position p_lc (3) in
// the SfM reference frame l, and the point X_l (3). With X_c = R(q_lc)^T (X_l - p_lc):
//     r = (X_c.x / X_c.z, X_c.y / X_c.z) - observed      (normalized image plane)
// Analytic Jacobians, rotation perturbed on the right, q (x) Exp(dtheta):
//     dX_c/ddtheta = [X_c]x,   dX_c/dp = -R^T,   dX_c/dX = R^T.
// The orientation block follows the "lifted" convention of QuaternionRightManifold: its 4 ambient
// Jacobian columns hold the 3 tangent derivatives and a zero column, and PlusJacobian = [I3; 0].
#pragma once

#include <ceres/manifold.h>
#include <ceres/sized_cost_function.h>

#include <Eigen/Core>

namespace vins_estimator {

class QuaternionRightManifold : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 4; }
  int TangentSize() const override { return 3; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

class SfmReprojectionCost : public ceres::SizedCostFunction<2, 4, 3, 3> {
 public:
  explicit SfmReprojectionCost(const Eigen::Vector2d& observed) : observed_(observed) {}
  // Fails (returns false) when the point is on the camera plane (|z| < 1e-9).
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  Eigen::Vector2d observed_;
};

}  // namespace vins_estimator
