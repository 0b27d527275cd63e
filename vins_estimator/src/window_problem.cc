#include "window_problem.h"

#include <ceres/ceres.h>

#include <algorithm>

#include "vins_estimator/schur_dogleg_solver.h"

namespace vins_estimator {

namespace {

class CeresWindowProblem : public WindowProblem {
 public:
  CeresWindowProblem() : problem_(problemOptions()) {}

  void addBlock(double* x, int size, const ceres::Manifold* manifold) override {
    // Ceres takes a non-const manifold but never changes it.
    problem_.AddParameterBlock(x, size, const_cast<ceres::Manifold*>(manifold));
    ordering_->AddElementToGroup(x, 1);
  }
  void addInverseDepth(double* x) override {
    problem_.AddParameterBlock(x, 1);
    ordering_->AddElementToGroup(x, 0);
    has_inverse_depths_ = true;
  }
  void setConstant(double* x) override { problem_.SetParameterBlockConstant(x); }
  bool hasBlock(double* x) const override { return problem_.HasParameterBlock(x); }
  void addResidual(ceres::CostFunction* cost, ceres::LossFunction* loss,
                   const std::vector<double*>& blocks) override {
    problem_.AddResidualBlock(cost, loss, blocks);
  }

  SolveOutcome solve(const WindowOptimizerOptions& o) override {
    ceres::Solver::Options options;
    options.linear_solver_type = ceres::DENSE_SCHUR;
    options.trust_region_strategy_type = ceres::DOGLEG;
    options.max_num_iterations = o.max_iterations;
    if (o.max_solver_time > 0.0) options.max_solver_time_in_seconds = o.max_solver_time;
    options.num_threads = o.num_threads;
    options.logging_type = ceres::SILENT;
    if (has_inverse_depths_) options.linear_solver_ordering = ordering_;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem_, &summary);
    SolveOutcome outcome;
    outcome.usable = summary.IsSolutionUsable();
    // Ceres lists the initial evaluation as iteration 0: the steps taken are one fewer.
    outcome.iterations = std::max(0, static_cast<int>(summary.iterations.size()) - 1);
    outcome.initial_cost = summary.initial_cost;
    outcome.final_cost = summary.final_cost;
    outcome.message = summary.message;
    // Ceres marks an iteration as an invalid step when its linear solve failed (the "Linear
    // solver failure" warning, silenced here) or gave a step that is not finite or does not
    // reduce the linearized cost (IterationSummary::step_is_valid); iteration 0 is the initial
    // evaluation. The summary cannot tell those causes apart, so the message names all three.
    int failed_steps = 0;
    for (size_t i = 1; i < summary.iterations.size(); ++i) {
      if (!summary.iterations[i].step_is_valid) ++failed_steps;
    }
    if (!outcome.usable) {
      outcome.failure = "unusable result: " + summary.message;
    } else if (failed_steps > 0) {
      outcome.failure = "no valid step (linear solver failure, or a step not finite or not "
                        "reducing the linearized cost) in " +
                        std::to_string(failed_steps) + " of " +
                        std::to_string(outcome.iterations) + " iterations (" + summary.message +
                        ")";
    }
    return outcome;
  }

  bool marginalCovariance(const std::vector<const double*>& blocks,
                          const std::vector<TangentInformation>& added,
                          Eigen::MatrixXd* covariance) override {
    // Ceres' own estimate (sparse QR of the whole Jacobian): costly, but this solver is the
    // comparison path, not the default. The added information joins as residuals whose
    // Jacobian is its square root, for the estimate only.
    std::vector<std::unique_ptr<ceres::CostFunction>> added_costs;
    std::vector<ceres::ResidualBlockId> added_ids;
    for (const TangentInformation& info : added) {
      added_costs.push_back(std::make_unique<InformationSquareRoot>(
          info.information, problem_.ParameterBlockSize(info.block)));
      added_ids.push_back(problem_.AddResidualBlock(added_costs.back().get(), nullptr,
                                                    const_cast<double*>(info.block)));
    }
    const bool ok = ceresCovariance(blocks, covariance);
    for (ceres::ResidualBlockId id : added_ids) problem_.RemoveResidualBlock(id);
    return ok;
  }

 private:
  // r = A dx with A^T A = information, on a block whose manifold's plus-Jacobian selects the
  // tangent columns (PoseManifold, or none): the Jacobian in ambient columns is [A 0].
  class InformationSquareRoot : public ceres::CostFunction {
   public:
    InformationSquareRoot(const Eigen::MatrixXd& information, int ambient_size) {
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(information);
      root_ = eigen.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal() *
              eigen.eigenvectors().transpose();
      set_num_residuals(static_cast<int>(root_.rows()));
      mutable_parameter_block_sizes()->push_back(ambient_size);
    }
    bool Evaluate(double const* const* /*x*/, double* residuals,
                  double** jacobians) const override {
      Eigen::Map<Eigen::VectorXd>(residuals, root_.rows()).setZero();  // only its slope matters
      if (jacobians && jacobians[0]) {
        const int ambient = parameter_block_sizes()[0];
        Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J(
            jacobians[0], root_.rows(), ambient);
        J.setZero();
        J.leftCols(root_.cols()) = root_;
      }
      return true;
    }

   private:
    Eigen::MatrixXd root_;
  };

  bool ceresCovariance(const std::vector<const double*>& blocks, Eigen::MatrixXd* covariance) {
    ceres::Covariance::Options options;
    options.apply_loss_function = true;
    ceres::Covariance estimator(options);
    std::vector<std::pair<const double*, const double*>> pairs;
    for (const double* a : blocks) {
      for (const double* b : blocks) {
        if (a <= b) pairs.emplace_back(a, b);
      }
    }
    if (!estimator.Compute(pairs, &problem_)) return false;
    std::vector<const double*> ordered(blocks.begin(), blocks.end());
    int size = 0;
    for (const double* x : blocks) size += problem_.ParameterBlockTangentSize(x);
    covariance->resize(size, size);
    if (!estimator.GetCovarianceMatrixInTangentSpace(ordered, covariance->data())) return false;
    // Row-major from Ceres; symmetric, so the column-major copy reads the same.
    return covariance->allFinite();
  }

 private:
  static ceres::Problem::Options problemOptions() {
    ceres::Problem::Options options;
    options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    return options;
  }

  ceres::Problem problem_;
  std::shared_ptr<ceres::ParameterBlockOrdering> ordering_ =
      std::make_shared<ceres::ParameterBlockOrdering>();
  bool has_inverse_depths_ = false;
};

class SchurDoglegWindowProblem : public WindowProblem {
 public:
  void addBlock(double* x, int size, const ceres::Manifold* manifold) override {
    solver_.addParameterBlock(x, size, manifold);
  }
  void addInverseDepth(double* x) override { solver_.addEliminatedBlock(x); }
  void setConstant(double* x) override { solver_.setParameterBlockConstant(x); }
  bool hasBlock(double* x) const override { return solver_.hasParameterBlock(x); }
  void addResidual(ceres::CostFunction* cost, ceres::LossFunction* loss,
                   const std::vector<double*>& blocks) override {
    solver_.addResidualBlock(cost, loss, blocks);
  }
  bool marginalCovariance(const std::vector<const double*>& blocks,
                          const std::vector<TangentInformation>& added,
                          Eigen::MatrixXd* covariance) override {
    return solver_.marginalCovariance(blocks, covariance, added);
  }

  SolveOutcome solve(const WindowOptimizerOptions& o) override {
    SchurDoglegOptions options;
    options.max_iterations = o.max_iterations;
    options.max_solver_time = o.max_solver_time;
    options.min_model_decrease = o.min_model_decrease;
    return solver_.solve(options);  // sliced: the step counts stay in the solver
  }

 private:
  SchurDoglegSolver solver_;
};

}  // namespace

std::unique_ptr<WindowProblem> makeWindowProblem(const WindowOptimizerOptions& options) {
  if (options.solver == WindowSolver::kCeresDogleg) return std::make_unique<CeresWindowProblem>();
  return std::make_unique<SchurDoglegWindowProblem>();
}

}  // namespace vins_estimator
