// Trust-region dogleg for the sliding window's least-squares problem, specialized to its
// structure: a few dozen "camera-side" variables (poses, velocities and biases, extrinsic, time
// offset) that form a small dense reduced system, and hundreds of one-dimensional variables (the
// inverse depths), each touched at most once per residual, that are eliminated exactly by the
// Schur complement. The cost functions, loss functions and manifolds are the Ceres ones used
// everywhere else; only the minimizer is specialized. Ceres' DENSE_SCHUR has no fixed-size kernel
// for one-dimensional eliminated blocks and spends most of a window solve in per-block overhead;
// this solver does the same algebra in dense Eigen kernels.
//
// The algorithm follows Ceres' TRADITIONAL DOGLEG (the original VINS-Mono's choice): a
// Gauss-Newton step with a tiny Levenberg-Marquardt regularization, the Cauchy point, and Powell's
// dogleg between them inside a trust region measured in Jacobi-scaled variables (each scaled by
// 1 + its Jacobian column norm); a rejected step shrinks the region and reuses the steps. Each
// trial state is evaluated with its Jacobians at once (nearly all steps are accepted, and the
// trial's linearization is then the next one: one pass over the residuals per step). Robust
// losses are handled as Ceres' Corrector does (Triggs et al.); the function / gradient /
// parameter tolerances are Ceres' defaults.
#pragma once

#include <Eigen/Core>

#include <string>
#include <unordered_map>
#include <vector>

#include "vins_estimator/factor/gauss_newton_hessian.h"
#include "vins_estimator/normal_equations.h"
#include "vins_estimator/solve_outcome.h"

namespace ceres {
class CostFunction;
class LossFunction;
class Manifold;
}  // namespace ceres

namespace vins_estimator {

struct SchurDoglegOptions {
  int max_iterations = 8;          // steps tried, accepted or not (Ceres counts the same way)
  double max_solver_time = 0.0;    // s; <= 0: no limit
  double function_tolerance = 1e-6;   // stop when |cost change| <= this * cost
  double gradient_tolerance = 1e-10;  // stop when max |gradient| <= this
  double parameter_tolerance = 1e-8;  // stop when |step| <= this * (|x| + this)
  // Stop, without taking it, when the full Gauss-Newton step predicts a cost decrease below this
  // (absolute; 0 = off, as Ceres). For whitened residuals the cost is chi^2 / 2 and the predicted
  // decrease is d^T H d / 2, so the state is then within sqrt(2 * this) standard deviations
  // (Mahalanobis) of the linearized optimum: further steps change nothing measurable.
  double min_model_decrease = 0.0;
  double initial_trust_radius = 1e4;
  double min_trust_radius = 1e-32;
  double max_trust_radius = 1e16;
  double min_relative_decrease = 1e-3;  // least gain ratio of an accepted step
  // Regularization of the Gauss-Newton step: mu * diag(J^T J), mu raised 10x while the system is
  // not positive definite.
  double min_mu = 1e-8;
  double max_mu = 1.0;
  double min_diagonal = 1e-6;  // clamp of diag(J^T J) in that regularization
  double max_diagonal = 1e32;
};

struct SchurDoglegSummary : SolveOutcome {
  int successful_steps = 0;
  // No damping up to max_mu made the Gauss-Newton system factorizable (non-finite or wildly
  // scaled Jacobians): the solve stopped without a step from that linearization.
  bool linear_solver_failed = false;
};

// Information (inverse covariance) on one parameter block's tangent space.
struct TangentInformation {
  const double* block = nullptr;
  Eigen::MatrixXd information;  // tangent_size x tangent_size, symmetric positive semi-definite
};

class SchurDoglegSolver {
 public:
  // A variable of the reduced (dense) system; `manifold` may be null (Euclidean). Adding a block
  // twice is an error (std::invalid_argument).
  void addParameterBlock(double* x, int size, const ceres::Manifold* manifold = nullptr);
  // A one-dimensional Euclidean variable eliminated by the Schur complement.
  void addEliminatedBlock(double* x);
  void setParameterBlockConstant(double* x);
  bool hasParameterBlock(const double* x) const { return index_.count(x) > 0; }

  // The blocks must have been added, in the order the cost function expects them; at most one of
  // them may be an eliminated block. `loss` may be null. Neither is owned: both must outlive
  // solve().
  void addResidualBlock(const ceres::CostFunction* cost, const ceres::LossFunction* loss,
                        const std::vector<double*>& blocks);

  int numResidualBlocks() const { return static_cast<int>(residuals_.size()); }

  // Minimizes in place, writing the final state into the blocks.
  SchurDoglegSummary solve(const SchurDoglegOptions& options);

  // Marginal covariance of the tangent-space variables of `blocks` (non-constant camera-side
  // blocks, in this order; rows and columns follow it), the landmarks and every other variable
  // marginalized out: the inverse of the Gauss-Newton information J^T J, from the reduced system
  // at the last solve()'s solution (one more build and factorization of the reduced system, without
  // damping). Residuals are whitened, so this is the covariance in the problem's own units. False
  // when there is no solution to linearize at, the information is singular (an unobservable
  // direction with no prior), or a block is constant or eliminated.
  // `added`: information put on blocks' tangent spaces for this covariance only (a gauge prior
  // on directions no residual observes); the solution is not changed by it.
  bool marginalCovariance(const std::vector<const double*>& blocks, Eigen::MatrixXd* covariance,
                          const std::vector<TangentInformation>& added = {});

 private:
  struct Block {
    double* x = nullptr;
    int size = 0;
    int tangent_size = 0;
    const ceres::Manifold* manifold = nullptr;
    bool eliminated = false;
    bool constant = false;
    int offset = -1;          // reduced-system column (camera side) or landmark index
    int state_offset = 0;     // ambient offset in the candidate state buffer
    int plus_jacobian_offset = -1;  // into Linearization::plus_jacobians (manifold blocks)
  };
  // A residual block's parameter blocks are the slots first_slot .. first_slot + num_blocks - 1
  // of the per-slot arrays below.
  struct ResidualBlock {
    const ceres::CostFunction* cost = nullptr;
    const ceres::LossFunction* loss = nullptr;
    int first_slot = 0;
    int num_blocks = 0;
    int num_residuals = 0;
    int landmark = -1;        // index of the eliminated variable, or -1
    int landmark_slot = -1;   // its slot, or -1
    int residual_offset = 0;  // into Linearization::residuals
    // Set (in prepare()) for loss-free cost functions that give J^T J themselves.
    const GaussNewtonHessianProvider* hessian_provider = nullptr;
  };
  // Coupling W of one eliminated variable with the camera-side blocks of its residuals.
  struct Landmark {
    std::vector<normal_equations::CouplingBlock> blocks;  // sorted by offset, as in the row
    int coupling_offset = 0;                               // into coupling_buffer_
  };
  // Residuals (robust-corrected) and tangent Jacobians at one state.
  struct Linearization {
    std::vector<double> residuals, jacobians, plus_jacobians;
    std::vector<char> plus_is_selection;  // per block: plus-Jacobian = [I; 0], a column slice
  };

  int blockIndex(const double* x) const;
  void prepare();
  // Cost and linearization at the blocks' state or at the candidate. False if a cost function
  // fails or returns non-finite values.
  bool evaluate(bool at_candidate, Linearization* lin, double* cost);
  void updatePlusJacobians(bool at_candidate, Linearization* lin) const;
  // J^T J (camera block H_cc, landmark diagonal H_ll, coupling W) and J^T r of the current
  // linearization; returns max |J^T r|.
  double buildNormalEquations();
  // H_cc += the Hessian a GaussNewtonHessianProvider residual gives (non-constant blocks).
  void addProvidedHessian(const ResidualBlock& rb);
  // (H + mu D) step = -g with the landmarks eliminated; false when the reduced system is not
  // positive definite.
  bool solveGaussNewton(double mu, const SchurDoglegOptions& options);
  // The reduced system with damping mu into reduced_rhs_, landmark_inverse_ and reduced_, which
  // then holds its upper Cholesky factor. False when it is not positive definite.
  bool factorizeReducedSystem(double mu, const SchurDoglegOptions& options,
                              const std::vector<TangentInformation>& added = {});
  // W_l^T v_c: landmark l's coupling row times a camera-side vector.
  double couplingTimes(int l, const Eigen::VectorXd& v_c) const;
  // H v (undamped), v and result split as camera side / landmarks.
  void multiplyHessian(const Eigen::VectorXd& v_c, const Eigen::VectorXd& v_l,
                       Eigen::VectorXd* out_c, Eigen::VectorXd* out_l) const;
  void computeCauchyStep();
  // The dogleg step for `radius` from the Gauss-Newton and Cauchy steps, into step_c_ / step_l_;
  // true when it is the full Gauss-Newton step.
  bool doglegStep(double radius);
  double scaledNorm(const Eigen::VectorXd& v_c, const Eigen::VectorXd& v_l) const;
  void writeCandidate();
  void acceptCandidate();

  std::vector<Block> blocks_;
  std::unordered_map<const double*, int> index_;
  std::vector<ResidualBlock> residuals_;
  std::vector<Landmark> landmarks_;
  bool prepared_ = false;

  int camera_size_ = 0;    // dimension of the reduced system
  int num_landmarks_ = 0;
  // Per slot: the block, its tangent Jacobian's start in a Linearization (-1: constant), its
  // part of the landmark's coupling row in coupling_buffer_ (-1: none), the parameter pointers.
  std::vector<int> slot_block_, slot_jacobian_offset_, slot_coupling_offset_;
  std::vector<const double*> current_pointers_, candidate_pointers_;
  std::vector<double*> jacobian_pointers_;  // scratch for one Evaluate call
  std::vector<double> candidate_state_;
  Linearization linearizations_[2];
  int current_ = 0;  // the linearization at the blocks' state
  std::vector<double> ambient_jacobian_buffer_;
  std::vector<double> coupling_buffer_;
  std::vector<normal_equations::JacobianBlock> camera_jacobians_;  // scratch: one residual's
  normal_equations::Accumulator accumulator_;
  Eigen::MatrixXd provided_hessian_;  // scratch for GaussNewtonHessianProvider residuals

  // Normal equations at the current state, camera side (c) and landmarks (l).
  Eigen::MatrixXd H_cc_;
  Eigen::VectorXd g_c_, H_ll_, g_l_;
  Eigen::VectorXd scale_c_, scale_l_;  // Jacobi scaling: 1 + Jacobian column norm
  Eigen::MatrixXd reduced_;  // after factorizeReducedSystem: its upper Cholesky factor U (U^T U)
  bool has_solution_linearization_ = false;  // linearizations_[current_] is the last solution's
  bool normal_equations_current_ = false;    // H_cc_, W, g are those of linearizations_[current_]
  Eigen::VectorXd reduced_rhs_, landmark_inverse_;
  // The two steps of the current linearization, and the dogleg step built from them.
  Eigen::VectorXd gauss_newton_c_, gauss_newton_l_, cauchy_c_, cauchy_l_;
  bool have_cauchy_step_ = false;
  Eigen::VectorXd step_c_, step_l_;
  Eigen::VectorXd product_c_, product_l_;  // scratch for multiplyHessian
};

}  // namespace vins_estimator
