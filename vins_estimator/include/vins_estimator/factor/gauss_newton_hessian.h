// A cost function that can give its Gauss-Newton Hessian J^T J directly, cheaper than the
// solver's product of its Jacobian (the marginalization prior: J = J_p M(x), with J_p constant
// and M block-diagonal, so J^T J = M^T (J_p^T J_p) M). SchurDoglegSolver uses it for residuals
// without a loss function.
#pragma once

#include <Eigen/Core>

namespace vins_estimator {

class GaussNewtonHessianProvider {
 public:
  virtual ~GaussNewtonHessianProvider() = default;
  // J^T J at `parameters`, over all parameter blocks in their order (constant ones too), in the
  // tangent coordinates of the Jacobians that Evaluate() gives through the blocks' manifolds
  // (PoseManifold for 7-dim blocks): a symmetric matrix of the summed tangent sizes.
  virtual void gaussNewtonHessian(double const* const* parameters,
                                  Eigen::MatrixXd* hessian) const = 0;
};

}  // namespace vins_estimator
