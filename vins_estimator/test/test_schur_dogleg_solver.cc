// SchurDoglegSolver against Ceres (DENSE_SCHUR + DOGLEG) on a window-like problem: poses on the
// pose manifold, inverse depths eliminated, visual factors with a robust loss, Euclidean
// "velocity" blocks tied to the poses, and a dense prior wider than the dense-product threshold
// that gives its Hessian itself (GaussNewtonHessianProvider, which Ceres does not use).
// Both must reach the same minimum, also on a manifold whose plus-Jacobian is not a column
// selection (Ceres' quaternion); plus the solver's contract (constant blocks, bad input,
// budgets, failing cost functions).
#include "vins_estimator/schur_dogleg_solver.h"
#include "window_problem.h"

#include "vins_estimator/factor/gauss_newton_hessian.h"
#include "vins_estimator/factor/pose_manifold.h"
#include "vins_estimator/factor/projection_factor.h"

#include "random_state.h"

#include <Eigen/Geometry>
#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

namespace vins_estimator {
namespace {

using testing_support::RandomState;

// r = (p_{k+1} - p_k) - v_k dt: ties a Euclidean 3-vector to two poses' positions (the position
// part of a pose is Euclidean in the manifold's tangent, so the 7-dim Jacobian is exact there).
class VelocityFactor : public ceres::SizedCostFunction<3, 7, 7, 3> {
 public:
  VelocityFactor(double dt, double weight) : dt_(dt), weight_(weight) {}
  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    for (int i = 0; i < 3; ++i) residuals[i] = weight_ * (x[1][i] - x[0][i] - x[2][i] * dt_);
    if (!jacobians) return true;
    for (int b = 0; b < 3; ++b) {
      if (!jacobians[b]) continue;
      const int cols = b == 2 ? 3 : 7;
      Eigen::Map<Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor>> J(jacobians[b], 3, cols);
      J.setZero();
      const double d = b == 0 ? -1.0 : (b == 1 ? 1.0 : -dt_);
      J.leftCols<3>() = weight_ * d * Eigen::Matrix3d::Identity();
    }
    return true;
  }

 private:
  double dt_, weight_;
};

// r = A (y - y0), y the stacked positions of some poses and some velocity blocks: a dense prior
// with more rows than the solver's dense-product threshold, which also hands the solver its
// Hessian (as the marginalization prior does).
class LinearPrior : public ceres::CostFunction, public GaussNewtonHessianProvider {
 public:
  LinearPrior(Eigen::MatrixXd A, Eigen::VectorXd y0, std::vector<int> block_sizes)
      : A_(std::move(A)), y0_(std::move(y0)) {
    set_num_residuals(static_cast<int>(A_.rows()));
    for (int s : block_sizes) mutable_parameter_block_sizes()->push_back(s);
  }
  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    const std::vector<int32_t>& sizes = parameter_block_sizes();
    Eigen::VectorXd y(3 * sizes.size());
    for (size_t b = 0; b < sizes.size(); ++b) {
      for (int i = 0; i < 3; ++i) y(3 * b + i) = x[b][i];
    }
    Eigen::Map<Eigen::VectorXd>(residuals, A_.rows()) = A_ * (y - y0_);
    if (!jacobians) return true;
    for (size_t b = 0; b < sizes.size(); ++b) {
      if (!jacobians[b]) continue;
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J(
          jacobians[b], A_.rows(), sizes[b]);
      J.setZero();
      J.leftCols(3) = A_.middleCols(3 * b, 3);
    }
    return true;
  }
  void gaussNewtonHessian(double const* const* /*x*/, Eigen::MatrixXd* hessian) const override {
    // Tangent columns: 6 per pose block, 3 per velocity block; A acts on the first 3 of each.
    const std::vector<int32_t>& sizes = parameter_block_sizes();
    std::vector<int> offsets;
    int total = 0;
    for (int32_t s : sizes) {
      offsets.push_back(total);
      total += s == 7 ? 6 : s;
    }
    const Eigen::MatrixXd AtA = A_.transpose() * A_;
    hessian->setZero(total, total);
    for (size_t a = 0; a < sizes.size(); ++a) {
      for (size_t b = 0; b < sizes.size(); ++b) {
        hessian->block<3, 3>(offsets[a], offsets[b]) = AtA.block<3, 3>(3 * a, 3 * b);
      }
    }
  }

 private:
  Eigen::MatrixXd A_;
  Eigen::VectorXd y0_;
};

// Fails to evaluate when its parameter goes negative.
class FailingFactor : public ceres::SizedCostFunction<1, 1> {
 public:
  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    if (x[0][0] < 0.0) return false;
    residuals[0] = x[0][0] - 1.0;
    if (jacobians && jacobians[0]) jacobians[0][0] = 1.0;
    return true;
  }
};

// A sliding-window-like problem with its state in one object, so that two copies can be solved
// by the two solvers.
struct WindowLikeProblem {
  static constexpr int kPoses = 6;
  static constexpr int kFeatures = 80;
  std::vector<std::array<double, 7>> poses;
  std::vector<std::array<double, 3>> velocities;
  std::array<double, 7> extrinsic{};
  std::vector<double> inverse_depths;
  struct Visual {
    int feature, i, j;
    Eigen::Vector3d ray_i, ray_j;
  };
  std::vector<Visual> visuals;
  std::vector<std::shared_ptr<ceres::CostFunction>> costs;
  std::vector<std::vector<double*>> cost_blocks;  // filled by bind()
  std::vector<bool> robust;
  Eigen::MatrixXd prior_A;
  Eigen::VectorXd prior_y0;

  explicit WindowLikeProblem(unsigned seed) {
    RandomState random(seed);
    testing_support::writePose(Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity(),
                               extrinsic.data());
    std::vector<Eigen::Vector3d> p(kPoses);
    std::vector<Eigen::Quaterniond> q(kPoses);
    for (int k = 0; k < kPoses; ++k) {
      p[k] = Eigen::Vector3d(0.3 * k, 0.05 * k * k, 0.0);
      q[k] = random.rotation(0.1);
    }
    std::vector<Eigen::Vector3d> points(kFeatures);
    for (Eigen::Vector3d& pw : points) {
      pw = Eigen::Vector3d(random.uniform(-3, 4), random.uniform(-2, 2), random.uniform(3, 8));
    }
    const auto observe = [&](int k, const Eigen::Vector3d& pw) {
      const Eigen::Vector3d pc = q[k].conjugate() * (pw - p[k]);
      Eigen::Vector3d ray = pc / pc.z();
      ray.head<2>() += Eigen::Vector2d(random.uniform(-1, 1), random.uniform(-1, 1)) / 460.0;
      return ray;
    };
    for (int f = 0; f < kFeatures; ++f) {
      const int first = f % 3;
      const Eigen::Vector3d pc = q[first].conjugate() * (points[f] - p[first]);
      inverse_depths.push_back(1.0 / pc.z() * random.uniform(0.8, 1.25));  // perturbed
      const Eigen::Vector3d ray_i = observe(first, points[f]);
      for (int j = first + 1; j < kPoses; ++j) {
        Visual v{f, first, j, ray_i, observe(j, points[f])};
        if (f == 7 && j == kPoses - 1) v.ray_j.head<2>() += Eigen::Vector2d(0.05, -0.04);  // outlier
        visuals.push_back(v);
      }
    }
    for (int k = 0; k < kPoses; ++k) {
      std::array<double, 7> pose;
      testing_support::writePose(p[k] + random.vector(0.05), q[k] * random.rotation(0.02),
                                 pose.data());
      poses.push_back(pose);
      std::array<double, 3> v{};
      if (k + 1 < kPoses) {
        const Eigen::Vector3d velocity = (p[k + 1] - p[k]) / 0.1 + random.vector(0.2);
        for (int i = 0; i < 3; ++i) v[i] = velocity(i);
      }
      velocities.push_back(v);
    }
    // Prior on the positions of poses 0, 1 and velocities 0, 1 (gauge and scale fixed by it,
    // together with the constant rotation of pose 0 set by the callers).
    prior_A = Eigen::MatrixXd::Identity(20, 12) * 50.0;
    for (int r = 12; r < 20; ++r) prior_A.row(r) = Eigen::RowVectorXd::Constant(12, 1.0 + r);
    prior_y0.resize(12);
    prior_y0 << p[0], p[1], (p[1] - p[0]) / 0.1, (p[2] - p[1]) / 0.1;
  }

  // The residual blocks on this object's state (costs shared between copies).
  void bind(const ProjectionOptions& options) {
    costs.clear();
    cost_blocks.clear();
    robust.clear();
    for (const Visual& v : visuals) {
      costs.push_back(std::make_shared<ProjectionFactor>(v.ray_i, v.ray_j, options));
      cost_blocks.push_back({poses[v.i].data(), poses[v.j].data(), extrinsic.data(),
                             &inverse_depths[v.feature]});
      robust.push_back(true);
    }
    for (int k = 0; k + 1 < kPoses; ++k) {
      costs.push_back(std::make_shared<VelocityFactor>(0.1, 10.0));
      cost_blocks.push_back({poses[k].data(), poses[k + 1].data(), velocities[k].data()});
      robust.push_back(false);
    }
    costs.push_back(std::make_shared<LinearPrior>(prior_A, prior_y0, std::vector<int>{7, 7, 3, 3}));
    cost_blocks.push_back(
        {poses[0].data(), poses[1].data(), velocities[0].data(), velocities[1].data()});
    robust.push_back(false);
  }
};

constexpr double kTightTolerance = 1e-14;

void addToSchurDogleg(WindowLikeProblem& problem, const ceres::LossFunction* loss,
                      PoseManifold* manifold, SchurDoglegSolver& solver) {
  for (auto& pose : problem.poses) solver.addParameterBlock(pose.data(), 7, manifold);
  for (auto& v : problem.velocities) solver.addParameterBlock(v.data(), 3);
  solver.addParameterBlock(problem.extrinsic.data(), 7, manifold);
  solver.setParameterBlockConstant(problem.extrinsic.data());
  for (double& d : problem.inverse_depths) solver.addEliminatedBlock(&d);
  for (size_t k = 0; k < problem.costs.size(); ++k) {
    solver.addResidualBlock(problem.costs[k].get(), problem.robust[k] ? loss : nullptr,
                            problem.cost_blocks[k]);
  }
}

SchurDoglegOptions tightOptions(int max_iterations, double min_model_decrease = 0.0) {
  SchurDoglegOptions options;
  options.max_iterations = max_iterations;
  options.function_tolerance = options.gradient_tolerance = options.parameter_tolerance =
      kTightTolerance;
  options.min_model_decrease = min_model_decrease;
  return options;
}

SchurDoglegSummary solveWithSchurDogleg(WindowLikeProblem& problem, const ceres::LossFunction* loss,
                                        PoseManifold* manifold, int max_iterations,
                                        double min_model_decrease = 0.0) {
  SchurDoglegSolver solver;
  addToSchurDogleg(problem, loss, manifold, solver);
  return solver.solve(tightOptions(max_iterations, min_model_decrease));
}

ceres::Problem::Options sharedProblemOptions() {
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  return problem_options;
}

// The problem's blocks and residuals in `ceres_problem`; returns the Schur ordering (depths first).
std::shared_ptr<ceres::ParameterBlockOrdering> addToCeres(WindowLikeProblem& problem,
                                                          ceres::LossFunction* loss,
                                                          PoseManifold* manifold,
                                                          ceres::Problem& ceres_problem) {
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  for (auto& pose : problem.poses) {
    ceres_problem.AddParameterBlock(pose.data(), 7, manifold);
    ordering->AddElementToGroup(pose.data(), 1);
  }
  for (auto& v : problem.velocities) {
    ceres_problem.AddParameterBlock(v.data(), 3);
    ordering->AddElementToGroup(v.data(), 1);
  }
  ceres_problem.AddParameterBlock(problem.extrinsic.data(), 7, manifold);
  ordering->AddElementToGroup(problem.extrinsic.data(), 1);
  ceres_problem.SetParameterBlockConstant(problem.extrinsic.data());
  for (double& d : problem.inverse_depths) {
    ceres_problem.AddParameterBlock(&d, 1);
    ordering->AddElementToGroup(&d, 0);
  }
  for (size_t k = 0; k < problem.costs.size(); ++k) {
    ceres_problem.AddResidualBlock(problem.costs[k].get(), problem.robust[k] ? loss : nullptr,
                                   problem.cost_blocks[k]);
  }
  return ordering;
}

ceres::Solver::Summary solveWithCeres(WindowLikeProblem& problem, ceres::LossFunction* loss,
                                      PoseManifold* manifold) {
  ceres::Problem ceres_problem(sharedProblemOptions());
  const auto ordering = addToCeres(problem, loss, manifold, ceres_problem);
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_SCHUR;
  options.trust_region_strategy_type = ceres::DOGLEG;
  options.linear_solver_ordering = ordering;
  options.max_num_iterations = 200;
  options.function_tolerance = options.gradient_tolerance = options.parameter_tolerance =
      kTightTolerance;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &ceres_problem, &summary);
  return summary;
}

class SchurDoglegAgainstCeres : public testing::TestWithParam<int> {};

TEST_P(SchurDoglegAgainstCeres, ReachesTheSameMinimum) {
  ProjectionOptions projection;
  PoseManifold manifold;
  std::unique_ptr<ceres::LossFunction> loss;
  if (GetParam() == 0) loss = std::make_unique<ceres::HuberLoss>(1.0);
  if (GetParam() == 1) loss = std::make_unique<ceres::CauchyLoss>(1.0);
  // GetParam() == 2: no loss.

  WindowLikeProblem ours(42), theirs(42);
  ours.bind(projection);
  theirs.bind(projection);
  const SchurDoglegSummary summary = solveWithSchurDogleg(ours, loss.get(), &manifold, 200);
  const ceres::Solver::Summary ceres_summary = solveWithCeres(theirs, loss.get(), &manifold);

  ASSERT_TRUE(summary.usable) << summary.message;
  ASSERT_TRUE(ceres_summary.IsSolutionUsable());
  double max_state_difference = 0.0;
  for (int k = 0; k < WindowLikeProblem::kPoses; ++k) {
    for (int i = 0; i < 7; ++i) {
      max_state_difference =
          std::max(max_state_difference, std::abs(ours.poses[k][i] - theirs.poses[k][i]));
    }
  }
  for (size_t f = 0; f < ours.inverse_depths.size(); ++f) {
    max_state_difference = std::max(
        max_state_difference, std::abs(ours.inverse_depths[f] - theirs.inverse_depths[f]));
  }
  std::printf("  figure: loss %d: final cost %.9g vs Ceres %.9g (rel. threshold 1e-7), "
              "max pose / depth difference %.2e (threshold 1e-6), %d vs %d iterations\n",
              GetParam(), summary.final_cost, ceres_summary.final_cost, max_state_difference,
              summary.iterations, static_cast<int>(ceres_summary.iterations.size()) - 1);
  EXPECT_NEAR(summary.initial_cost, ceres_summary.initial_cost, 1e-9 * ceres_summary.initial_cost);
  EXPECT_LT(summary.final_cost, 0.1 * summary.initial_cost);  // down to the noise
  EXPECT_NEAR(summary.final_cost, ceres_summary.final_cost, 1e-7 * ceres_summary.final_cost)
      << summary.message << " / " << ceres_summary.message;
  for (int k = 0; k < WindowLikeProblem::kPoses; ++k) {
    for (int i = 0; i < 7; ++i) EXPECT_NEAR(ours.poses[k][i], theirs.poses[k][i], 1e-6);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(ours.velocities[k][i], theirs.velocities[k][i], 1e-5);
  }
  for (size_t f = 0; f < ours.inverse_depths.size(); ++f) {
    EXPECT_NEAR(ours.inverse_depths[f], theirs.inverse_depths[f], 1e-6);
  }
  // The constant extrinsic is untouched.
  EXPECT_EQ(ours.extrinsic, theirs.extrinsic);
  EXPECT_EQ(ours.extrinsic[6], 1.0);
}

INSTANTIATE_TEST_SUITE_P(HuberCauchyNone, SchurDoglegAgainstCeres, testing::Values(0, 1, 2));

// r = R(q) (d a) - b: a rotation on Ceres' quaternion manifold, whose plus-Jacobian is not a
// column selection (the pose manifold's is), and an eliminated scale d per observation.
struct RotatedScaledPoint {
  RotatedScaledPoint(const Eigen::Vector3d& a, const Eigen::Vector3d& b) : a(a), b(b) {}
  template <typename T>
  bool operator()(const T* q, const T* d, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> rotation(q);
    Eigen::Map<Eigen::Matrix<T, 3, 1>> r(residual);
    r = rotation * (a.cast<T>() * d[0]) - b.cast<T>();
    return true;
  }
  Eigen::Vector3d a, b;
};

TEST(SchurDoglegSolver, ReachesCeresMinimumOnAManifoldThatIsNotASelection) {
  const Eigen::Quaterniond truth(
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()));
  std::vector<std::unique_ptr<ceres::CostFunction>> costs;
  std::srand(7);
  for (int k = 0; k < 12; ++k) {
    const Eigen::Vector3d a = Eigen::Vector3d::Random();
    const Eigen::Vector3d b =
        truth * (a * (1.0 + 0.5 * k / 12.0)) + 0.01 * Eigen::Vector3d::Random();
    costs.emplace_back(new ceres::AutoDiffCostFunction<RotatedScaledPoint, 3, 4, 1>(
        new RotatedScaledPoint(a, b)));
  }
  ceres::EigenQuaternionManifold manifold;
  auto start = [](std::vector<double>* q, std::vector<double>* d) {
    const Eigen::Quaterniond q0(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()));
    *q = {q0.x(), q0.y(), q0.z(), q0.w()};
    d->assign(12, 1.0);
  };
  std::vector<double> q_ours, d_ours, q_ceres, d_ceres;
  start(&q_ours, &d_ours);
  start(&q_ceres, &d_ceres);

  SchurDoglegSolver solver;
  solver.addParameterBlock(q_ours.data(), 4, &manifold);
  for (double& d : d_ours) solver.addEliminatedBlock(&d);
  for (int k = 0; k < 12; ++k) {
    solver.addResidualBlock(costs[k].get(), nullptr, {q_ours.data(), &d_ours[k]});
  }
  SchurDoglegOptions options;
  options.max_iterations = 100;
  options.function_tolerance = options.gradient_tolerance = options.parameter_tolerance =
      kTightTolerance;
  const SchurDoglegSummary summary = solver.solve(options);

  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  problem.AddParameterBlock(q_ceres.data(), 4, &manifold);
  for (int k = 0; k < 12; ++k) {
    problem.AddResidualBlock(costs[k].get(), nullptr, q_ceres.data(), &d_ceres[k]);
  }
  ceres::Solver::Options ceres_options;
  ceres_options.linear_solver_type = ceres::DENSE_QR;
  ceres_options.max_num_iterations = 100;
  ceres_options.function_tolerance = ceres_options.gradient_tolerance =
      ceres_options.parameter_tolerance = kTightTolerance;
  ceres_options.logging_type = ceres::SILENT;
  ceres::Solver::Summary ceres_summary;
  ceres::Solve(ceres_options, &problem, &ceres_summary);

  ASSERT_TRUE(summary.usable) << summary.message;
  std::printf("  figure: quaternion manifold: final cost %.9g vs Ceres %.9g (rel. threshold "
              "1e-7)\n", summary.final_cost, ceres_summary.final_cost);
  EXPECT_LT(summary.final_cost, 1e-3 * summary.initial_cost);
  EXPECT_NEAR(summary.final_cost, ceres_summary.final_cost, 1e-7 * ceres_summary.final_cost);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(q_ours[i], q_ceres[i], 1e-6);
  for (int k = 0; k < 12; ++k) EXPECT_NEAR(d_ours[k], d_ceres[k], 1e-6);
}

TEST(SchurDoglegSolver, SpendsAtMostItsIterationBudget) {
  ProjectionOptions projection;
  PoseManifold manifold;
  ceres::HuberLoss loss(1.0);
  WindowLikeProblem problem(7);
  problem.bind(projection);
  const SchurDoglegSummary summary = solveWithSchurDogleg(problem, &loss, &manifold, 2);
  EXPECT_TRUE(summary.usable);
  EXPECT_EQ(summary.iterations, 2);
  EXPECT_LT(summary.final_cost, summary.initial_cost);
  EXPECT_EQ(summary.message, "iteration limit reached");
}

TEST(SchurDoglegSolver, StopsWhenTheModelPredictsANegligibleDecrease) {
  ProjectionOptions projection;
  PoseManifold manifold;
  ceres::HuberLoss loss(1.0);
  WindowLikeProblem converged(11), stopped(11);
  converged.bind(projection);
  stopped.bind(projection);
  const SchurDoglegSummary full = solveWithSchurDogleg(converged, &loss, &manifold, 200);
  const double min_decrease = 0.005;
  const SchurDoglegSummary early =
      solveWithSchurDogleg(stopped, &loss, &manifold, 200, min_decrease);
  std::printf("  figure: %d iterations (cost %.9g) instead of %d (cost %.9g)\n", early.iterations,
              early.final_cost, full.iterations, full.final_cost);
  ASSERT_TRUE(early.usable);
  EXPECT_EQ(early.message, "converged: the Gauss-Newton step predicts a negligible decrease");
  EXPECT_LT(early.iterations, full.iterations);
  // Within the quadratic model's prediction of the optimum (2x for its error).
  EXPECT_GE(early.final_cost, full.final_cost - 1e-9);
  EXPECT_LE(early.final_cost, full.final_cost + 2.0 * min_decrease);
}

TEST(SchurDoglegSolver, RejectsInconsistentProblems) {
  SchurDoglegSolver solver;
  double a[1] = {1.0}, b[1] = {2.0}, c[3] = {0, 0, 0};
  solver.addEliminatedBlock(a);
  solver.addEliminatedBlock(b);
  EXPECT_THROW(solver.addEliminatedBlock(a), std::invalid_argument);
  EXPECT_THROW(solver.addParameterBlock(nullptr, 3), std::invalid_argument);
  PoseManifold manifold;
  EXPECT_THROW(solver.addParameterBlock(c, 3, &manifold), std::invalid_argument);  // 7 != 3

  // A residual on two eliminated blocks cannot be eliminated block by block.
  struct Difference : ceres::SizedCostFunction<1, 1, 1> {
    bool Evaluate(double const* const* x, double* r, double** J) const override {
      r[0] = x[0][0] - x[1][0];
      if (J && J[0]) J[0][0] = 1.0;
      if (J && J[1]) J[1][0] = -1.0;
      return true;
    }
  } difference;
  EXPECT_THROW(solver.addResidualBlock(&difference, nullptr, {a, b}), std::invalid_argument);
  double unknown[1] = {0.0};
  EXPECT_THROW(solver.addResidualBlock(&difference, nullptr, {a, unknown}), std::invalid_argument);
  solver.addParameterBlock(c, 3);
  EXPECT_THROW(solver.addResidualBlock(&difference, nullptr, {a, c}), std::invalid_argument);

  // The refused residuals left nothing behind: a valid one on the same solver still solves.
  double anchor[1] = {5.0};
  solver.addParameterBlock(anchor, 1);
  solver.setParameterBlockConstant(anchor);
  solver.setParameterBlockConstant(c);
  solver.addResidualBlock(&difference, nullptr, {a, anchor});
  solver.addResidualBlock(&difference, nullptr, {b, anchor});
  const SchurDoglegSummary summary = solver.solve(SchurDoglegOptions());
  EXPECT_TRUE(summary.usable) << summary.message;
  EXPECT_NEAR(a[0], 5.0, 1e-6);
  EXPECT_NEAR(b[0], 5.0, 1e-6);
}

TEST(SchurDoglegSolver, FailingEvaluationsLeaveTheStateUsable) {
  // Initial state that cannot be evaluated: nothing changes, the summary says so.
  {
    SchurDoglegSolver solver;
    double x[1] = {-1.0};
    FailingFactor factor;
    solver.addParameterBlock(x, 1);
    solver.addResidualBlock(&factor, nullptr, {x});
    const SchurDoglegSummary summary = solver.solve(SchurDoglegOptions());
    EXPECT_FALSE(summary.usable);
    EXPECT_EQ(x[0], -1.0);
  }
  // The unconstrained minimum (x = -1.97) lies where the cost fails to evaluate (x < 0): steps
  // into it are rejected, the trust region shrinks, and the state stays evaluable.
  struct Pull : ceres::SizedCostFunction<1, 1> {
    bool Evaluate(double const* const* x, double* r, double** J) const override {
      r[0] = 10.0 * (x[0][0] + 2.0);  // pulls x towards -2, inside the failing region
      if (J && J[0]) J[0][0] = 10.0;
      return true;
    }
  } pull;
  SchurDoglegSolver solver;
  double x[1] = {3.0};
  FailingFactor factor;
  solver.addParameterBlock(x, 1);
  solver.addResidualBlock(&factor, nullptr, {x});
  solver.addResidualBlock(&pull, nullptr, {x});
  SchurDoglegOptions options;
  options.max_iterations = 100;
  const SchurDoglegSummary summary = solver.solve(options);
  EXPECT_TRUE(summary.usable);
  EXPECT_GE(x[0], 0.0);
  EXPECT_LT(summary.final_cost, summary.initial_cost);
  EXPECT_GT(summary.iterations, summary.successful_steps);  // some steps were rejected
}

// The marginal covariance at the solution (the landmarks and the other states marginalized out)
// equals Ceres' covariance estimate. The window is ill-conditioned (curvatures from 0.02 to 1e7),
// so the solver's damping, though tiny next to the largest, would shrink the weakest variances by
// 40 %: the covariance must come from an undamped factorization.
TEST(SchurDoglegSolver, MarginalCovarianceMatchesCeres) {
  ProjectionOptions projection;
  PoseManifold manifold;
  WindowLikeProblem problem(42);
  problem.bind(projection);
  SchurDoglegSolver solver;
  addToSchurDogleg(problem, nullptr, &manifold, solver);
  // The last velocity has no residual: its information is zero, so no covariance exists
  // (checked below); held constant, it is out of the system.
  solver.setParameterBlockConstant(problem.velocities.back().data());
  const int newest = WindowLikeProblem::kPoses - 1;
  const std::vector<const double*> blocks = {problem.poses[newest].data(),
                                             problem.velocities[newest - 1].data(),
                                             problem.poses[2].data()};
  Eigen::MatrixXd ours;
  EXPECT_FALSE(solver.marginalCovariance(blocks, &ours));  // no solution yet
  ASSERT_TRUE(solver.solve(tightOptions(200)).usable);
  ASSERT_TRUE(solver.marginalCovariance(blocks, &ours));
  ASSERT_EQ(ours.rows(), 15);
  ASSERT_EQ(ours.cols(), 15);
  Eigen::MatrixXd unused;
  EXPECT_FALSE(solver.marginalCovariance({problem.extrinsic.data()}, &unused));  // constant
  EXPECT_FALSE(solver.marginalCovariance({&problem.inverse_depths[0]}, &unused));  // eliminated

  ceres::Problem ceres_problem(sharedProblemOptions());
  addToCeres(problem, nullptr, &manifold, ceres_problem);
  ceres::Covariance::Options options;
  options.algorithm_type = ceres::DENSE_SVD;
  ceres::Covariance covariance(options);
  std::vector<std::pair<const double*, const double*>> pairs;
  for (const double* a : blocks) {
    for (const double* b : blocks) pairs.emplace_back(a, b);
  }
  ASSERT_TRUE(covariance.Compute(pairs, &ceres_problem));
  Eigen::Matrix<double, 15, 15, Eigen::RowMajor> theirs;
  ASSERT_TRUE(covariance.GetCovarianceMatrixInTangentSpace(blocks, theirs.data()));

  const double relative = (ours - theirs).norm() / theirs.norm();
  double worst_diagonal = 0.0;
  for (int i = 0; i < 15; ++i) {
    worst_diagonal = std::max(worst_diagonal, std::abs(ours(i, i) / theirs(i, i) - 1.0));
  }
  std::printf("  figure: marginal covariance vs Ceres: relative difference %.2e, worst diagonal "
              "ratio - 1 %.2e (thresholds 1e-5)\n", relative, worst_diagonal);
  EXPECT_LT(relative, 1e-5);
  EXPECT_LT(worst_diagonal, 1e-5);
  EXPECT_TRUE(ours.isApprox(ours.transpose(), 1e-12));

  // With the residual-free velocity free, the information is singular: no covariance.
  WindowLikeProblem singular(42);
  singular.bind(projection);
  SchurDoglegSolver singular_solver;
  addToSchurDogleg(singular, nullptr, &manifold, singular_solver);
  ASSERT_TRUE(singular_solver.solve(tightOptions(200)).usable);
  EXPECT_FALSE(singular_solver.marginalCovariance({singular.poses[newest].data()}, &unused));
}

// Both window solvers report a solve that could not do its job (SolveOutcome::failure)
// instead of passing it on silently; a normal solve reports none.
TEST(WindowProblem, ReportsAFailedSolveWithEitherSolver) {
  for (const WindowSolver which : {WindowSolver::kSchurDogleg, WindowSolver::kCeresDogleg}) {
    WindowOptimizerOptions options;
    options.solver = which;
    {
      std::unique_ptr<WindowProblem> problem = makeWindowProblem(options);
      double x[1] = {-1.0};  // FailingFactor cannot evaluate here
      FailingFactor factor;
      problem->addBlock(x, 1, nullptr);
      problem->addResidual(&factor, nullptr, {x});
      const SolveOutcome outcome = problem->solve(options);
      EXPECT_FALSE(outcome.usable);
      EXPECT_EQ(outcome.failure.rfind("unusable result", 0), 0u) << outcome.failure;
    }
    std::unique_ptr<WindowProblem> problem = makeWindowProblem(options);
    double x[1] = {3.0};
    FailingFactor factor;
    problem->addBlock(x, 1, nullptr);
    problem->addResidual(&factor, nullptr, {x});
    const SolveOutcome outcome = problem->solve(options);
    EXPECT_TRUE(outcome.usable);
    EXPECT_TRUE(outcome.failure.empty()) << outcome.failure;
    EXPECT_NEAR(x[0], 1.0, 1e-6);
  }
}

}  // namespace
}  // namespace vins_estimator
