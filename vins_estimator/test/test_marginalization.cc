// MarginalizationInfo / MarginalizationFactor:
//  (a) a linear-Gaussian chain: solving the full problem equals solving the remaining blocks
//      with the prior, also after a second marginalization that re-marginalizes the prior across
//      a window shift;
//  (b) a nonlinear window (IMU + visual factors, priors): the prior against an independent
//      dense Gauss-Newton model of the marginalized terms (see the comment there for exactly
//      what is compared and why it is exact);
//  plus the prior factor's Jacobians, determinism and error handling.
#include "vins_estimator/factor/imu_factor.h"
#include "vins_estimator/factor/marginalization_factor.h"
#include "vins_estimator/factor/pose_manifold.h"
#include "vins_estimator/factor/projection_factor.h"
#include "vins_estimator/marginalization.h"

#include "numeric_jacobian.h"
#include "random_state.h"
#include "synthetic_motion.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <memory>
#include <set>

namespace vins_estimator {
namespace {

using testing_support::RandomState;
using testing_support::RowMajorMatrix;

// r = sum_k A_k x_k - z (linear in every block).
class LinearFactor : public ceres::CostFunction {
 public:
  LinearFactor(std::vector<Eigen::MatrixXd> A, Eigen::VectorXd z) : A_(std::move(A)), z_(std::move(z)) {
    set_num_residuals(static_cast<int>(z_.size()));
    for (const Eigen::MatrixXd& a : A_) mutable_parameter_block_sizes()->push_back(static_cast<int>(a.cols()));
  }
  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    Eigen::Map<Eigen::VectorXd> r(residuals, z_.size());
    r = -z_;
    for (size_t k = 0; k < A_.size(); ++k) {
      r += A_[k] * Eigen::Map<const Eigen::VectorXd>(x[k], A_[k].cols());
      if (jacobians != nullptr && jacobians[k] != nullptr) {
        Eigen::Map<RowMajorMatrix>(jacobians[k], A_[k].rows(), A_[k].cols()) = A_[k];
      }
    }
    return true;
  }

 private:
  std::vector<Eigen::MatrixXd> A_;
  Eigen::VectorXd z_;
};

struct LinearTerm {
  std::shared_ptr<LinearFactor> factor;
  std::vector<int> blocks;  // variable indices
};

ceres::Solver::Options exactSolverOptions() {
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.initial_trust_region_radius = 1e16;  // Gauss-Newton steps
  options.max_trust_region_radius = 1e32;
  options.max_num_iterations = 20;
  options.function_tolerance = 1e-20;
  options.gradient_tolerance = 1e-20;
  options.parameter_tolerance = 1e-20;
  return options;
}

ceres::Problem::Options nonOwningProblemOptions() {
  ceres::Problem::Options options;
  options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  return options;
}

TEST(Marginalization, LinearGaussianMatchesFullSolution) {
  RandomState random(101);
  const int num_vars = 6;
  const std::vector<int> sizes = {3, 3, 2, 3, 3, 2};
  auto randomMatrix = [&](int rows, int cols) {
    Eigen::MatrixXd m(rows, cols);
    for (int i = 0; i < rows; ++i)
      for (int j = 0; j < cols; ++j) m(i, j) = random.uniform(-1.0, 1.0);
    return m;
  };
  auto randomVector = [&](int n) { return Eigen::VectorXd(randomMatrix(n, 1)); };
  std::vector<LinearTerm> terms;
  auto addTerm = [&](std::vector<int> vars, int rows) {
    std::vector<Eigen::MatrixXd> A;
    for (int v : vars) A.push_back(randomMatrix(rows, sizes[v]));
    terms.push_back({std::make_shared<LinearFactor>(A, randomVector(rows)), vars});
  };
  addTerm({0}, 3);  // prior on the first block
  for (int k = 0; k + 1 < num_vars; ++k) addTerm({k, k + 1}, 4);
  addTerm({0, 2}, 3);  // a "loop" touching two dropped-to-be blocks' neighbours
  addTerm({1, 3}, 3);
  addTerm({2, 4, 5}, 4);
  addTerm({5}, 2);

  // Full solution by dense least squares.
  std::vector<int> offsets(num_vars, 0);
  for (int v = 1; v < num_vars; ++v) offsets[v] = offsets[v - 1] + sizes[v - 1];
  const int total = offsets.back() + sizes.back();
  int rows = 0;
  for (const LinearTerm& t : terms) rows += t.factor->num_residuals();
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(rows, total);
  Eigen::VectorXd z = Eigen::VectorXd::Zero(rows);
  {
    int row = 0;
    for (const LinearTerm& t : terms) {
      const int m = t.factor->num_residuals();
      std::vector<std::vector<double>> x0;
      std::vector<double*> ptrs;
      for (int v : t.blocks) x0.emplace_back(sizes[v], 0.0);
      for (auto& x : x0) ptrs.push_back(x.data());
      Eigen::VectorXd r(m);
      std::vector<RowMajorMatrix> jac;
      std::vector<double*> jac_ptrs;
      for (int v : t.blocks) jac.emplace_back(m, sizes[v]);
      for (auto& j : jac) jac_ptrs.push_back(j.data());
      t.factor->Evaluate(ptrs.data(), r.data(), jac_ptrs.data());
      for (size_t k = 0; k < t.blocks.size(); ++k) J.block(row, offsets[t.blocks[k]], m, sizes[t.blocks[k]]) = jac[k];
      z.segment(row, m) = -r;  // r(0) = -z
      row += m;
    }
  }
  const Eigen::VectorXd x_full = J.colPivHouseholderQr().solve(z);

  // Window 1: blocks live here; marginalize variables 0 and 1 at an arbitrary linearization point.
  std::vector<std::vector<double>> window(num_vars);
  for (int v = 0; v < num_vars; ++v) {
    const Eigen::VectorXd x = randomVector(sizes[v]) * 5.0;
    window[v].assign(x.data(), x.data() + sizes[v]);
  }
  auto marginalizeOut = [&](const std::set<int>& drop, std::vector<std::vector<double>>& blocks,
                            const std::vector<LinearTerm>& pool, MarginalizationInfo* info,
                            std::vector<LinearTerm>* remaining) {
    for (const LinearTerm& t : pool) {
      std::vector<double*> ptrs;
      std::vector<int> drop_indices;
      for (size_t k = 0; k < t.blocks.size(); ++k) {
        ptrs.push_back(blocks[t.blocks[k]].data());
        if (drop.count(t.blocks[k])) drop_indices.push_back(static_cast<int>(k));
      }
      if (drop_indices.empty()) {
        remaining->push_back(t);
      } else {
        info->addResidualBlock(t.factor, nullptr, ptrs, drop_indices);
      }
    }
  };
  auto solveWithPrior = [&](std::vector<std::vector<double>>& blocks, const std::vector<LinearTerm>& pool,
                            const MarginalizationFactor& prior, const std::vector<double*>& prior_blocks) {
    ceres::Problem problem(nonOwningProblemOptions());
    for (const LinearTerm& t : pool) {
      std::vector<double*> ptrs;
      for (int v : t.blocks) ptrs.push_back(blocks[v].data());
      problem.AddResidualBlock(t.factor.get(), nullptr, ptrs);
    }
    problem.AddResidualBlock(const_cast<MarginalizationFactor*>(&prior), nullptr, prior_blocks);
    ceres::Solver::Summary summary;
    ceres::Solve(exactSolverOptions(), &problem, &summary);
    EXPECT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
  };
  auto maxError = [&](std::vector<std::vector<double>>& blocks, int first_var) {
    double worst = 0.0;
    for (int v = first_var; v < num_vars; ++v)
      for (int i = 0; i < sizes[v]; ++i)
        worst = std::max(worst, std::abs(blocks[v][i] - x_full(offsets[v] + i)));
    return worst;
  };

  auto info1 = std::make_shared<MarginalizationInfo>(3);
  std::vector<LinearTerm> remaining1;
  marginalizeOut({0, 1}, window, terms, info1.get(), &remaining1);
  info1->marginalize();
  EXPECT_EQ(info1->droppedTangentSize(), 6);
  EXPECT_EQ(info1->keptTangentSize(), 2 + 3);  // the terms on 0 and 1 also touch 2 and 3
  const MarginalizationFactor prior1(*info1);
  solveWithPrior(window, remaining1, prior1, info1->keptParameterBlocks());
  const double error1 = maxError(window, 2);
  std::printf("  figure: linear, 1st marginalization: max |x - x_full| = %.2e (threshold 1e-9)\n",
              error1);
  EXPECT_LT(error1, 1e-9);

  // Window shift: every block moves to new storage; the prior follows through the address map.
  std::vector<std::vector<double>> shifted(num_vars);
  MarginalizationInfo::AddressShift shift;
  for (int v = 2; v < num_vars; ++v) {
    shifted[v] = window[v];
    for (auto& x : shifted[v]) x += random.uniform(-3.0, 3.0);  // a different linearization point
    shift[window[v].data()] = shifted[v].data();
  }
  // Window 2: drop variable 2, re-marginalizing the first prior together with its terms.
  auto info2 = std::make_shared<MarginalizationInfo>(2);
  auto prior1_term = std::make_shared<MarginalizationFactor>(*info1);
  const std::vector<double*> prior1_blocks = info1->keptParameterBlocks(shift);
  std::vector<int> prior1_drop;
  for (size_t k = 0; k < prior1_blocks.size(); ++k)
    if (prior1_blocks[k] == shifted[2].data()) prior1_drop.push_back(static_cast<int>(k));
  info2->addResidualBlock(prior1_term, nullptr, prior1_blocks, prior1_drop);
  std::vector<LinearTerm> remaining2;
  marginalizeOut({2}, shifted, remaining1, info2.get(), &remaining2);
  info2->marginalize();
  const MarginalizationFactor prior2(*info2);
  solveWithPrior(shifted, remaining2, prior2, info2->keptParameterBlocks());
  const double error2 = maxError(shifted, 3);
  std::printf("  figure: linear, 2nd marginalization after shift: max |x - x_full| = %.2e "
              "(threshold 1e-9)\n", error2);
  EXPECT_LT(error2, 1e-9);
}


// ---------------------------------------------------------------------------------------------
// Nonlinear window.

// r = W [p - p_ref; Log(q_ref^-1 q)] on a pose, Jacobians in the PoseManifold convention.
class PosePriorFactor : public ceres::SizedCostFunction<6, 7> {
 public:
  PosePriorFactor(const double* reference, double weight)
      : reference_(reference, reference + 7), weight_(weight) {}
  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    const PoseManifold manifold;
    manifold.Minus(x[0], reference_.data(), residuals);
    for (int i = 0; i < 6; ++i) residuals[i] *= weight_;
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, 6, 7, Eigen::RowMajor>> J(jacobians[0]);
      J.setZero();
      J.leftCols<6>() = weight_ * PoseManifold::minusTangentJacobian(x[0], reference_.data());
    }
    return true;
  }

 private:
  std::vector<double> reference_;
  double weight_;
};

// Three frames (pose + speed-bias), an extrinsic, and features anchored in frame 0; the terms
// on frame 0 (its priors, the IMU factor 0-1, the visual factors of its features) are the ones
// a window marginalizes when frame 0 leaves.
struct NonlinearWindow {
  static constexpr int kFrames = 3;
  static constexpr int kFeatures = 8;
  double pose[kFrames][7];
  double speed_bias[kFrames][9];
  double extrinsic[7];
  double inverse_depth[kFeatures][1];

  struct Term {
    std::shared_ptr<ceres::CostFunction> cost;
    std::shared_ptr<ceres::LossFunction> loss;
    std::vector<double*> blocks;
    std::vector<int> drop;
  };
  std::vector<Term> marginalized_terms;
  PoseManifold manifold;

  std::vector<double*> droppedBlocks() {
    std::vector<double*> out = {pose[0], speed_bias[0]};
    for (auto& d : inverse_depth) out.push_back(d);
    return out;
  }
  std::vector<double*> keptBlocks() { return {pose[1], speed_bias[1], pose[2], extrinsic}; }

  explicit NonlinearWindow(bool robust_visual_loss) {
    using testing_support::writePose;
    const Eigen::Vector3d kGravity(0.0, 0.0, 9.81);
    const testing_support::SmoothTrajectory trajectory = testing_support::SmoothTrajectory().scaled(2.0, 2.0);
    const Eigen::Vector3d ba(0.05, -0.03, 0.08), bg(0.01, -0.02, 0.005);
    RandomState random(77);
    const double frame_dt = 0.1;
    // True states.
    for (int k = 0; k < kFrames; ++k) {
      const auto s = trajectory.at(k * frame_dt);
      writePose(s.p, s.q, pose[k]);
      Eigen::Map<Eigen::Matrix<double, 9, 1>>(speed_bias[k]) << s.v, ba, bg;
    }
    const Eigen::Quaterniond q_bc = expQuaternion(Eigen::Vector3d(-1.2, 1.2, -1.2));
    const Eigen::Vector3d t_bc(0.02, -0.06, 0.01);
    writePose(t_bc, q_bc, extrinsic);
    // Priors on frame 0 (as left by an earlier marginalization).
    marginalized_terms.push_back(
        {std::make_shared<PosePriorFactor>(pose[0], 100.0), nullptr, {pose[0]}, {0}});
    {
      const Eigen::MatrixXd W = 10.0 * Eigen::MatrixXd::Identity(9, 9);
      const Eigen::VectorXd ref = Eigen::Map<Eigen::VectorXd>(speed_bias[0], 9);
      marginalized_terms.push_back({std::make_shared<LinearFactor>(std::vector<Eigen::MatrixXd>{W}, W * ref),
                                    nullptr, {speed_bias[0]}, {0}});
    }
    // IMU factor 0-1 from the noise-free IMU of the trajectory.
    {
      Eigen::Vector3d acc, gyr;
      trajectory.imu(0.0, kGravity, ba, bg, &acc, &gyr);
      // Bias random walks larger than the EuRoC config's keep cond(H_mm) moderate (~1e5; with
      // the config's it is ~1e11 and any two summation orders agree only to ~1e-5 after the
      // Schur complement), so the identities below can be checked to 1e-8.
      const ImuNoise noise{0.08, 0.004, 0.05, 0.005};
      ImuPreintegration pre(acc, gyr, ba, bg, noise, kGravity);
      for (int i = 1; i <= 20; ++i) {
        trajectory.imu(i * 0.005, kGravity, ba, bg, &acc, &gyr);
        pre.push(0.005, acc, gyr);
      }
      marginalized_terms.push_back({std::make_shared<ImuFactor>(pre), nullptr,
                                    {pose[0], speed_bias[0], pose[1], speed_bias[1]}, {0, 1}});
    }
    // Features anchored in frame 0, seen again in frames 1 and 2 (rays with 1e-3 noise).
    std::shared_ptr<ceres::LossFunction> loss;
    if (robust_visual_loss) loss = std::make_shared<ceres::CauchyLoss>(1.0);
    const Eigen::Map<const Eigen::Vector3d> P0(pose[0]);
    const Eigen::Map<const Eigen::Quaterniond> Q0(pose[0] + 3);
    for (int f = 0; f < kFeatures; ++f) {
      const Eigen::Vector3d ray0(random.uniform(-0.4, 0.4), random.uniform(-0.3, 0.3), 1.0);
      const double depth = random.uniform(2.0, 6.0);
      inverse_depth[f][0] = 1.0 / depth;
      const Eigen::Vector3d pw = Q0 * (q_bc * (ray0 * depth) + t_bc) + P0;
      for (int j = 1; j < kFrames; ++j) {
        const Eigen::Map<const Eigen::Vector3d> Pj(pose[j]);
        const Eigen::Map<const Eigen::Quaterniond> Qj(pose[j] + 3);
        const Eigen::Vector3d pc = q_bc.conjugate() * (Qj.conjugate() * (pw - Pj) - t_bc);
        Eigen::Vector3d ray_j = pc / pc.z();
        ray_j.head<2>() += random.vector(1e-3).head<2>();
        marginalized_terms.push_back({std::make_shared<ProjectionFactor>(ray0, ray_j), loss,
                                      {pose[0], pose[j], extrinsic, inverse_depth[f]}, {0, 3}});
      }
    }
    // Move every state off the truth so the linearization point has real residuals.
    for (int k = 0; k < kFrames; ++k) {
      double delta[6];
      Eigen::Map<Eigen::Matrix<double, 6, 1>>(delta) << random.vector(0.05), random.vector(0.02);
      double moved[7];
      manifold.Plus(pose[k], delta, moved);
      std::copy(moved, moved + 7, pose[k]);
      Eigen::Map<Eigen::Matrix<double, 9, 1>> sb(speed_bias[k]);
      sb.head<3>() += random.vector(0.05);
      sb.segment<3>(3) += random.vector(0.01);
      sb.tail<3>() += random.vector(0.002);
    }
    for (auto& d : inverse_depth) d[0] *= random.uniform(0.9, 1.1);
  }

  void addTo(ceres::Problem* problem) {
    for (double* p : {pose[0], pose[1], pose[2], extrinsic}) problem->AddParameterBlock(p, 7, &manifold);
    for (const Term& t : marginalized_terms) problem->AddResidualBlock(t.cost.get(), t.loss.get(), t.blocks);
  }

  // Moves the dropped blocks to their optimum given the kept ones (as after a window solve).
  void optimizeDroppedGivenKept() {
    ceres::Problem problem(nonOwningProblemOptions());
    addTo(&problem);
    for (double* p : keptBlocks()) problem.SetParameterBlockConstant(p);
    ceres::Solver::Options options = exactSolverOptions();
    options.max_num_iterations = 100;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    EXPECT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
  }

  std::unique_ptr<MarginalizationInfo> marginalize(int threads) {
    auto info = std::make_unique<MarginalizationInfo>(threads);
    for (const Term& t : marginalized_terms) info->addResidualBlock(t.cost, t.loss, t.blocks, t.drop);
    info->marginalize();
    return info;
  }

  // Cost, residual, gradient and tangent Jacobian of the marginalized terms from Ceres, columns
  // ordered [dropped..., kept...] (kept in `kept_order`).
  struct Linearization {
    double cost;
    Eigen::VectorXd residual, gradient;
    Eigen::MatrixXd jacobian;
  };
  Linearization linearize(const std::vector<double*>& kept_order) {
    ceres::Problem problem(nonOwningProblemOptions());
    addTo(&problem);
    ceres::Problem::EvaluateOptions options;
    options.parameter_blocks = droppedBlocks();
    for (double* p : kept_order) options.parameter_blocks.push_back(p);
    Linearization out;
    std::vector<double> residuals, gradient;
    ceres::CRSMatrix crs;
    problem.Evaluate(options, &out.cost, &residuals, &gradient, &crs);
    out.residual = Eigen::Map<Eigen::VectorXd>(residuals.data(), residuals.size());
    out.gradient = Eigen::Map<Eigen::VectorXd>(gradient.data(), gradient.size());
    out.jacobian = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
    for (int row = 0; row < crs.num_rows; ++row)
      for (int k = crs.rows[row]; k < crs.rows[row + 1]; ++k) out.jacobian(row, crs.cols[k]) = crs.values[k];
    return out;
  }
};

constexpr int kDroppedTangent = 6 + 9 + NonlinearWindow::kFeatures;
constexpr int kKeptTangent = 6 + 9 + 6 + 6;

// Gradient of the prior at its linearization point, from MarginalizationFactor::Evaluate.
Eigen::VectorXd priorGradient(const MarginalizationInfo& info, double* cost_out = nullptr) {
  const MarginalizationFactor factor(info);
  const std::vector<double*> blocks = info.keptParameterBlocks();
  const auto J = testing_support::analyticTangentJacobians(factor, blocks);
  const Eigen::VectorXd r = testing_support::evaluateResidual(factor, blocks);
  Eigen::VectorXd g(info.keptTangentSize());
  int offset = 0;
  for (const Eigen::MatrixXd& Jk : J) {
    g.segment(offset, Jk.cols()) = Jk.transpose() * r;
    offset += static_cast<int>(Jk.cols());
  }
  if (cost_out != nullptr) *cost_out = 0.5 * r.squaredNorm();
  return g;
}

double relativeError(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).norm() / std::max(b.norm(), 1e-300);
}

// What is compared, and why it is exact. Let m(d) = 1/2 |r + J d|^2 be the Gauss-Newton model of
// the marginalized terms at the linearization point x0, d = [d_m (dropped), d_r (kept)], from an
// independent source (Ceres' own Problem::Evaluate Jacobian). Block elimination of a quadratic is
// exact, so with the prior p(d_r) = 1/2 |r_p + J_p d_r|^2:
//   (1) J_p^T J_p = H_rr - H_rm H_mm^-1 H_mr                  (Hessian of the marginal)
//   (2) J_p^T r_p = g_r - H_rm H_mm^-1 g_m, g = J^T r          (gradient of the marginal)
//   (3) p(d_r) + min_d m(d) = min_{d_m} m(d_m, d_r) for all d_r (the prior IS the marginal, up
//       to the constant min m that a residual cannot carry); checked at x0 (d_r = 0) and at
//       x0 (+) d_r for random d_r, with p evaluated by MarginalizationFactor at those states.
//   (4) With the dropped blocks at their optimum given the kept ones (g_m = 0, as after the
//       window solve), min_{d_m} m(d_m, 0) = m(0) = C(x0), the marginalized terms' actual cost:
//       prior cost at the linearization point + min m = marginalized cost.
TEST(Marginalization, NonlinearWindowPriorIsTheGaussNewtonMarginal) {
  NonlinearWindow window(false);
  window.optimizeDroppedGivenKept();
  const std::unique_ptr<MarginalizationInfo> info = window.marginalize(4);
  ASSERT_EQ(info->droppedTangentSize(), kDroppedTangent);
  ASSERT_EQ(info->keptTangentSize(), kKeptTangent);
  const std::vector<double*> kept = info->keptParameterBlocks();
  // First-appearance order: pose1, sb1 (IMU factor), extrinsic (first visual factor), pose2.
  ASSERT_EQ(kept, (std::vector<double*>{window.pose[1], window.speed_bias[1], window.extrinsic,
                                        window.pose[2]}));
  const NonlinearWindow::Linearization lin = window.linearize(kept);
  const int m = kDroppedTangent, n = kKeptTangent;
  const Eigen::MatrixXd H = lin.jacobian.transpose() * lin.jacobian;
  const Eigen::VectorXd g = lin.jacobian.transpose() * lin.residual;
  const Eigen::MatrixXd Hmm_inv = H.topLeftCorner(m, m).inverse();
  const Eigen::VectorXd eigenvalues =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(H.topLeftCorner(m, m)).eigenvalues();
  std::printf("  figure: condition number of H_mm = %.2e\n", eigenvalues.maxCoeff() / eigenvalues.minCoeff());
  const Eigen::MatrixXd schur =
      H.bottomRightCorner(n, n) - H.bottomLeftCorner(n, m) * Hmm_inv * H.topRightCorner(m, n);
  const Eigen::VectorXd schur_g = g.tail(n) - H.bottomLeftCorner(n, m) * Hmm_inv * g.head(m);

  const Eigen::MatrixXd& Jp = info->linearizedJacobian();
  const double hessian_error = relativeError(Jp.transpose() * Jp, schur);
  double prior_cost = 0.0;
  const double gradient_error = relativeError(priorGradient(*info, &prior_cost), schur_g);
  std::printf("  figure: (1) prior Hessian vs Schur complement of Ceres' J^T J: rel. error = %.2e "
              "(threshold 1e-8)\n", hessian_error);
  std::printf("  figure: (2) prior gradient vs marginal gradient: rel. error = %.2e (threshold 1e-8)\n",
              gradient_error);
  EXPECT_LT(hessian_error, 1e-8);
  EXPECT_LT(gradient_error, 1e-8);

  // (3) Least-squares minima by QR (stable): min over all, and over the dropped part only.
  const Eigen::MatrixXd Jm = lin.jacobian.leftCols(m), Jr = lin.jacobian.rightCols(n);
  auto minCost = [](const Eigen::MatrixXd& A, const Eigen::VectorXd& b) {
    const Eigen::VectorXd d = A.colPivHouseholderQr().solve(-b);
    return 0.5 * (b + A * d).squaredNorm();
  };
  const double min_all = minCost(lin.jacobian, lin.residual);
  const MarginalizationFactor prior(*info);
  RandomState random(5);
  double worst_identity = 0.0;
  for (int trial = 0; trial < 6; ++trial) {
    Eigen::VectorXd d_r = Eigen::VectorXd::Zero(n);
    if (trial > 0) for (int i = 0; i < n; ++i) d_r(i) = random.uniform(-1e-3, 1e-3);
    // Kept blocks at x0 (+) d_r.
    std::vector<std::vector<double>> moved;
    std::vector<double*> moved_ptrs;
    int offset = 0;
    for (const auto& block : info->keptBlocks()) {
      moved.emplace_back(block.size);
      if (block.size == 7) {
        window.manifold.Plus(block.linearization_point.data(), d_r.data() + offset, moved.back().data());
      } else {
        for (int i = 0; i < block.size; ++i) moved.back()[i] = block.linearization_point[i] + d_r(offset + i);
      }
      offset += block.tangent_size;
    }
    for (auto& v : moved) moved_ptrs.push_back(v.data());
    const double p = 0.5 * testing_support::evaluateResidual(prior, moved_ptrs).squaredNorm();
    const double marginal = minCost(Jm, lin.residual + Jr * d_r);
    worst_identity = std::max(worst_identity, std::abs(p + min_all - marginal) / marginal);
  }
  std::printf("  figure: (3) |p(d_r) + min m - min_dm m(dm, d_r)| / min_dm m = %.2e over 6 d_r "
              "(threshold 1e-8)\n", worst_identity);
  EXPECT_LT(worst_identity, 1e-8);

  // (4) At the conditional optimum the marginal at d_r = 0 is the actual cost.
  const double cost_error = std::abs(prior_cost + min_all - lin.cost) / lin.cost;
  std::printf("  figure: (4) marginalized cost C(x0) = %.6e, prior cost + min m = %.6e: rel. error = "
              "%.2e (threshold 1e-8)\n", lin.cost, prior_cost + min_all, cost_error);
  std::printf("  figure: dropped-block gradient at their optimum |g_m| = %.2e vs |g_r| = %.2e\n",
              g.head(m).norm(), g.tail(n).norm());
  EXPECT_LT(cost_error, 1e-8);
}

// The prior's gradient is that of the true (nonlinear) marginal phi(x_r) = min_{x_m} C(x_m, x_r)
// at the linearization point (envelope theorem, with the dropped blocks at their optimum); checked
// by re-solving for the dropped blocks at perturbed kept blocks. With a robust visual loss.
TEST(Marginalization, PriorGradientMatchesNonlinearMarginalWithRobustLoss) {
  NonlinearWindow window(true);
  window.optimizeDroppedGivenKept();
  const std::unique_ptr<MarginalizationInfo> info = window.marginalize(4);
  const Eigen::VectorXd prior_gradient = priorGradient(*info);

  // Ceres' gradient of the marginalized cost w.r.t. the kept blocks (losses included).
  const NonlinearWindow::Linearization lin = window.linearize(info->keptParameterBlocks());
  const Eigen::VectorXd ceres_gradient = lin.gradient.tail(kKeptTangent);
  const double gradient_error = relativeError(prior_gradient, ceres_gradient);
  std::printf("  figure: robust loss: prior gradient vs Ceres gradient over kept blocks: rel. error "
              "= %.2e (threshold 1e-6)\n", gradient_error);
  EXPECT_LT(gradient_error, 1e-6);

  // Numeric gradient of phi: perturb one kept tangent coordinate, re-optimize the dropped ones.
  // Each evaluation of phi restarts the inner solve from the same dropped values.
  const std::vector<double*> dropped = window.droppedBlocks();
  std::vector<std::vector<double>> dropped_start;
  for (double* p : dropped) {
    const int size = p == window.pose[0] ? 7 : p == window.speed_bias[0] ? 9 : 1;
    dropped_start.emplace_back(p, p + size);
  }
  auto restoreDropped = [&] {
    for (size_t k = 0; k < dropped.size(); ++k) {
      std::copy(dropped_start[k].begin(), dropped_start[k].end(), dropped[k]);
    }
  };
  auto phi = [&]() {
    window.optimizeDroppedGivenKept();
    ceres::Problem problem(nonOwningProblemOptions());
    window.addTo(&problem);
    double cost = 0.0;
    problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, nullptr);
    restoreDropped();
    return cost;
  };
  Eigen::VectorXd numeric(kKeptTangent);
  const double h = 1e-5;
  int offset = 0;
  for (const auto& block : info->keptBlocks()) {
    for (int c = 0; c < block.tangent_size; ++c) {
      double value[2];
      for (int side = 0; side < 2; ++side) {
        std::vector<double> delta(block.tangent_size, 0.0);
        delta[c] = side == 0 ? h : -h;
        if (block.size == 7) {
          window.manifold.Plus(block.linearization_point.data(), delta.data(), block.address);
        } else {
          for (int i = 0; i < block.size; ++i) block.address[i] = block.linearization_point[i] + delta[i];
        }
        value[side] = phi();
      }
      std::copy(block.linearization_point.begin(), block.linearization_point.end(), block.address);
      numeric(offset + c) = (value[0] - value[1]) / (2 * h);
    }
    offset += block.tangent_size;
  }
  const double envelope_error = relativeError(prior_gradient, numeric);
  std::printf("  figure: robust loss: prior gradient vs numeric gradient of min_xm C: rel. error = "
              "%.2e (threshold 1e-4)\n", envelope_error);
  EXPECT_LT(envelope_error, 1e-4);
}

TEST(Marginalization, ParallelAssemblyIsDeterministic) {
  NonlinearWindow window(true);
  const auto a = window.marginalize(4);
  const auto b = window.marginalize(4);
  const auto single = window.marginalize(1);
  EXPECT_EQ((a->linearizedJacobian() - b->linearizedJacobian()).norm(), 0.0);
  EXPECT_EQ((a->linearizedResidual() - b->linearizedResidual()).norm(), 0.0);
  const double thread_difference = relativeError(a->schurHessian(), single->schurHessian());
  // Only the summation order differs; the Schur complement amplifies its rounding by cond(H_mm).
  std::printf("  figure: 4 threads vs 1 thread Schur Hessian rel. difference = %.2e (threshold 1e-9)\n",
              thread_difference);
  EXPECT_LT(thread_difference, 1e-9);
}

// The prior's kept blocks moved from their linearization point by random steps of up to `scale`
// in each tangent coordinate.
std::vector<std::vector<double>> perturbedKeptState(const MarginalizationInfo& info,
                                                    const PoseManifold& manifold,
                                                    RandomState* random, double scale) {
  std::vector<std::vector<double>> state;
  for (const auto& block : info.keptBlocks()) {
    state.push_back(block.linearization_point);
    if (scale == 0.0) continue;
    if (block.size == 7) {
      double delta[6];
      Eigen::Map<Eigen::Matrix<double, 6, 1>>(delta) << random->vector(scale), random->vector(scale);
      manifold.Plus(block.linearization_point.data(), delta, state.back().data());
    } else {
      for (double& v : state.back()) v += random->uniform(-scale, scale);
    }
  }
  return state;
}

// Away from the linearization point the pose columns carry Jr^-1 of the rotation difference.
TEST(Marginalization, PriorFactorJacobiansMatchNumeric) {
  NonlinearWindow window(false);
  const auto info = window.marginalize(2);
  const MarginalizationFactor prior(*info);
  RandomState random(3);
  double worst = 0.0;
  for (int trial = 0; trial < 10; ++trial) {
    std::vector<std::vector<double>> state = perturbedKeptState(*info, window.manifold, &random, 0.5);
    std::vector<double*> ptrs;
    for (auto& s : state) ptrs.push_back(s.data());
    worst = std::max(worst, testing_support::maxRelativeJacobianError(
                                testing_support::analyticTangentJacobians(prior, ptrs),
                                testing_support::numericTangentJacobians(prior, ptrs)));
  }
  std::printf("  figure: MarginalizationFactor max relative Jacobian error = %.2e (threshold 1e-5)\n", worst);
  EXPECT_LT(worst, 1e-5);
}

// The Hessian the prior hands the window solver directly equals J^T J of its own Jacobians,
// at and away from the linearization point.
TEST(Marginalization, PriorGaussNewtonHessianIsJacobianProduct) {
  NonlinearWindow window(false);
  const auto info = window.marginalize(2);
  const MarginalizationFactor prior(*info);
  RandomState random(5);
  double worst = 0.0;
  for (int trial = 0; trial < 5; ++trial) {
    // Trial 0 at the linearization point.
    std::vector<std::vector<double>> state =
        perturbedKeptState(*info, window.manifold, &random, trial == 0 ? 0.0 : 0.5);
    std::vector<double*> ptrs;
    for (auto& s : state) ptrs.push_back(s.data());
    const auto J = testing_support::analyticTangentJacobians(prior, ptrs);
    Eigen::MatrixXd J_full(info->keptTangentSize(), info->keptTangentSize());
    int offset = 0;
    for (const Eigen::MatrixXd& Jk : J) {
      J_full.middleCols(offset, Jk.cols()) = Jk;
      offset += static_cast<int>(Jk.cols());
    }
    Eigen::MatrixXd provided;
    prior.gaussNewtonHessian(ptrs.data(), &provided);
    const Eigen::MatrixXd expected = J_full.transpose() * J_full;
    worst = std::max(worst, relativeError(provided, expected));
    EXPECT_LT((provided - provided.transpose()).norm(), 1e-9 * provided.norm());
  }
  std::printf("  figure: prior's provided Hessian vs J^T J rel. difference = %.2e (threshold 1e-10)\n",
              worst);
  EXPECT_LT(worst, 1e-10);
}

TEST(Marginalization, ClearErrors) {
  double a[3] = {0, 0, 0}, b[3] = {0, 0, 0}, c[2] = {0, 0};
  auto factor = std::make_shared<LinearFactor>(
      std::vector<Eigen::MatrixXd>{Eigen::MatrixXd::Identity(3, 3), Eigen::MatrixXd::Identity(3, 3)},
      Eigen::VectorXd::Ones(3));
  MarginalizationInfo info;
  EXPECT_THROW(info.addResidualBlock(nullptr, nullptr, {a, b}, {0}), std::invalid_argument);
  EXPECT_THROW(info.addResidualBlock(factor, nullptr, {a}, {0}), std::invalid_argument);
  EXPECT_THROW(info.addResidualBlock(factor, nullptr, {a, b}, {2}), std::invalid_argument);
  EXPECT_THROW(info.addResidualBlock(factor, nullptr, {a, nullptr}, {0}), std::invalid_argument);
  EXPECT_THROW(MarginalizationFactor unmarginalized(info), std::logic_error);
  info.addResidualBlock(factor, nullptr, {a, b}, {0});
  auto small = std::make_shared<LinearFactor>(std::vector<Eigen::MatrixXd>{Eigen::MatrixXd::Identity(2, 2)},
                                              Eigen::VectorXd::Ones(2));
  EXPECT_THROW(info.addResidualBlock(small, nullptr, {a}, {}), std::invalid_argument);  // a has size 3
  info.addResidualBlock(small, nullptr, {c}, {});
  info.marginalize();
  EXPECT_THROW(info.marginalize(), std::logic_error);
  EXPECT_THROW(info.addResidualBlock(small, nullptr, {c}, {}), std::logic_error);
  double b2[3];
  try {
    info.keptParameterBlocks({{b, b2}});  // c is missing from the shift
    FAIL() << "expected std::out_of_range";
  } catch (const std::out_of_range& e) {
    std::printf("  error: %s\n", e.what());
  }
  MarginalizationInfo everything_dropped;
  everything_dropped.addResidualBlock(factor, nullptr, {a, b}, {0, 1});
  EXPECT_THROW(everything_dropped.marginalize(), std::logic_error);
}

}  // namespace
}  // namespace vins_estimator
