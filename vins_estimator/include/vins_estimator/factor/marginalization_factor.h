// The prior left by marginalization: r = r_p + J_p (x (-) x0) over the kept blocks, with (-) the
// PoseManifold's Minus for 7-dim blocks and the plain difference for the others.
// Pose-block Jacobians follow the PoseManifold convention (6 tangent columns, zero 7th column):
// d r / d dtheta = J_p,theta Jr^-1(phi), phi the rotation part of x (-) x0.
#pragma once

#include "vins_estimator/factor/gauss_newton_hessian.h"
#include "vins_estimator/marginalization.h"

#include <ceres/cost_function.h>

#include <Eigen/Core>
#include <vector>

namespace vins_estimator {

class MarginalizationFactor : public ceres::CostFunction, public GaussNewtonHessianProvider {
 public:
  // Copies the prior out of a marginalized `info` (throws std::logic_error if it is not).
  // Add it with info.keptParameterBlocks(shift) as the parameter blocks.
  explicit MarginalizationFactor(const MarginalizationInfo& info);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;
  // M^T (J_p^T J_p) M with J_p^T J_p computed once: a few 3-column updates instead of an
  // n x n x n product per linearization.
  void gaussNewtonHessian(double const* const* parameters,
                          Eigen::MatrixXd* hessian) const override;

 private:
  struct Block {
    int size;
    int tangent_size;
    int tangent_offset;
    std::vector<double> linearization_point;
  };
  std::vector<Block> blocks_;
  Eigen::MatrixXd jacobian_;  // J_p
  Eigen::MatrixXd hessian_;   // J_p^T J_p
  Eigen::VectorXd residual_;  // r_p
};

}  // namespace vins_estimator
