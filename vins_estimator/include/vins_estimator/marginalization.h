// Marginalization (paper VI-D): turns the residual blocks attached to states that leave the
// sliding window into a linear prior on the states that stay.
//
// H = J^T J and b = -J^T r (J in tangent coordinates, robust losses applied as Ceres applies
// them) are built over all blocks the residuals touch, the dropped blocks are eliminated with
// the Schur complement (pseudo-inverse: eigenvalues <= 1e-8 are treated as zero), and the result
// A dx = b' is factored as A = J_p^T J_p, b' = -J_p^T r_p from a pivoted LDL^T of A (pivots
// <= 1e-8 are the unobservable directions and are dropped). The prior
// cost 1/2 |r_p + J_p (x (-) x0)|^2 then equals, up to a constant, the Gauss-Newton model of the
// marginalized terms minimized over the dropped variables (see MarginalizationFactor).
//
// Blocks of size 7 are poses (PoseManifold, tangent 6); all other blocks are Euclidean.
#pragma once

#include <ceres/cost_function.h>
#include <ceres/loss_function.h>

#include <Eigen/Core>
#include <memory>
#include <unordered_map>
#include <vector>

namespace vins_estimator {

class MarginalizationInfo {
 public:
  // A block that stays in the window: where it lived, its sizes, its offset in the prior's
  // columns, and its value at the linearization point.
  struct KeptBlock {
    double* address = nullptr;
    int size = 0;
    int tangent_size = 0;
    int tangent_offset = 0;
    std::vector<double> linearization_point;
  };

  // Old block address -> the address the same state has after the window shift.
  using AddressShift = std::unordered_map<const double*, double*>;

  explicit MarginalizationInfo(int num_threads = 4);

  // Adds a residual block on `parameter_blocks` (addresses as given to Ceres); the blocks whose
  // indices are in `drop_indices` are marginalized out (a block dropped by any residual is
  // dropped). `loss` may be null. Throws std::invalid_argument on inconsistent input.
  void addResidualBlock(std::shared_ptr<const ceres::CostFunction> cost,
                        std::shared_ptr<const ceres::LossFunction> loss,
                        std::vector<double*> parameter_blocks, std::vector<int> drop_indices);

  // Evaluates every residual block at the current parameter values (the linearization point),
  // builds H and b in parallel, and computes the prior. Throws std::runtime_error when a residual
  // fails to evaluate, std::logic_error when nothing would be kept or when called twice.
  void marginalize();

  bool isMarginalized() const { return marginalized_; }
  int numResidualBlocks() const { return static_cast<int>(terms_.size()); }
  int droppedTangentSize() const { return dropped_tangent_size_; }
  int keptTangentSize() const { return kept_tangent_size_; }
  const std::vector<KeptBlock>& keptBlocks() const { return kept_blocks_; }
  // Prior r_p(x) = linearizedResidual() + linearizedJacobian() * (x (-) x0), kept-block order.
  const Eigen::MatrixXd& linearizedJacobian() const { return linearized_jacobian_; }
  const Eigen::VectorXd& linearizedResidual() const { return linearized_residual_; }
  // linearizedJacobian()^T linearizedJacobian().
  const Eigen::MatrixXd& linearizedHessian() const { return linearized_hessian_; }
  // The marginalized system before factoring (A dx = b'), for inspection and tests.
  const Eigen::MatrixXd& schurHessian() const { return schur_hessian_; }
  const Eigen::VectorXd& schurGradient() const { return schur_b_; }

  // Addresses of the kept blocks (in order) after the window shift, for AddResidualBlock of the
  // MarginalizationFactor. Throws std::out_of_range naming the block when a kept block has no
  // entry in `shift`.
  std::vector<double*> keptParameterBlocks(const AddressShift& shift) const;
  // Addresses as they were at marginalization time.
  std::vector<double*> keptParameterBlocks() const;

 private:
  struct Term {
    std::shared_ptr<const ceres::CostFunction> cost;
    std::shared_ptr<const ceres::LossFunction> loss;
    std::vector<double*> blocks;
    std::vector<int> drop_indices;
  };
  struct BlockInfo {
    int size = 0;
    int tangent_size = 0;
    bool dropped = false;
    int tangent_offset = -1;  // column in H, assigned by marginalize()
  };

  void accumulateTerms(size_t begin, size_t end, Eigen::MatrixXd* H, Eigen::VectorXd* b) const;

  int num_threads_;
  bool marginalized_ = false;
  std::vector<Term> terms_;
  std::vector<double*> block_order_;  // first-appearance order: deterministic layout
  std::unordered_map<const double*, BlockInfo> blocks_;
  int dropped_tangent_size_ = 0;
  int kept_tangent_size_ = 0;
  std::vector<KeptBlock> kept_blocks_;
  Eigen::MatrixXd schur_hessian_;
  Eigen::VectorXd schur_b_;
  Eigen::MatrixXd linearized_jacobian_;
  Eigen::VectorXd linearized_residual_;
  Eigen::MatrixXd linearized_hessian_;
};

}  // namespace vins_estimator
