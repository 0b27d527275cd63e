// The window's least-squares problem as WindowOptimizer builds it, behind one interface with two
// solvers: the specialized Schur-complement dogleg (schur_dogleg_solver.h, the default)
// and Ceres' DENSE_SCHUR with the original's DOGLEG settings (for comparison and as a fallback).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "vins_estimator/schur_dogleg_solver.h"
#include "vins_estimator/solve_outcome.h"
#include "vins_estimator/window_optimizer.h"

namespace ceres {
class CostFunction;
class LossFunction;
class Manifold;
}  // namespace ceres

namespace vins_estimator {

class WindowProblem {
 public:
  virtual ~WindowProblem() = default;
  // A state of the reduced system (pose, speed/bias, extrinsic, time offset); `manifold` may be
  // null (Euclidean).
  virtual void addBlock(double* x, int size, const ceres::Manifold* manifold) = 0;
  // An inverse depth: eliminated first (Schur complement).
  virtual void addInverseDepth(double* x) = 0;
  virtual void setConstant(double* x) = 0;
  virtual bool hasBlock(double* x) const = 0;
  // Cost and loss are not owned and must outlive solve(); the blocks must have been added.
  virtual void addResidual(ceres::CostFunction* cost, ceres::LossFunction* loss,
                           const std::vector<double*>& blocks) = 0;
  virtual SolveOutcome solve(const WindowOptimizerOptions& options) = 0;
  // After solve(): the marginal covariance of the tangent-space variables of `blocks`
  // (non-constant states, in this order), everything else marginalized out. False when it cannot
  // be computed (no factorized system, a rank-deficient problem).
  // `added`: information for this covariance only (schur_dogleg_solver.h: TangentInformation).
  virtual bool marginalCovariance(const std::vector<const double*>& blocks,
                                  const std::vector<TangentInformation>& added,
                                  Eigen::MatrixXd* covariance) = 0;
};

std::unique_ptr<WindowProblem> makeWindowProblem(const WindowOptimizerOptions& options);

}  // namespace vins_estimator
