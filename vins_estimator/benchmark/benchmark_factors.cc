// Speed of the estimator's core math: per-call cost of the factors and the preintegration, and a
// full sliding-window solve + marginalization on a synthetic EuRoC-like window (11 frames at
// 10 Hz, 200 Hz IMU, ~150 features, Cauchy-robust visual factors, a marginalization prior),
// with the solver settings of the original (DENSE_SCHUR, DOGLEG, 8 iterations).
// Usage: vins_estimator_benchmark_factors [repetitions]   (prints a Markdown table)
#include "vins_estimator/dense_cholesky.h"
#include "vins_estimator/simd.h"
#include "vins_estimator/factor/imu_factor.h"
#include "vins_estimator/factor/marginalization_factor.h"
#include "vins_estimator/factor/pose_manifold.h"
#include "vins_estimator/factor/projection_factor.h"
#include "vins_estimator/factor/projection_td_factor.h"
#include "vins_estimator/marginalization.h"
#include "vins_estimator/schur_dogleg_solver.h"
#include "vins_estimator/so3.h"

#include "synthetic_motion.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>
#include <vector>

namespace vins_estimator {
namespace {

using Clock = std::chrono::steady_clock;
const Eigen::Vector3d kGravity(0.0, 0.0, 9.81);

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

template <typename Fn>
double nanosecondsPerCall(Fn fn, int calls) {
  const auto start = Clock::now();
  for (int i = 0; i < calls; ++i) fn();
  return std::chrono::duration<double, std::nano>(Clock::now() - start).count() / calls;
}

void writePose(const Eigen::Vector3d& p, const Eigen::Quaterniond& q, double* out) {
  Eigen::Map<Eigen::Vector3d>{out} = p;
  Eigen::Map<Eigen::Quaterniond>{out + 3} = q.normalized();
}

struct SimulatedLandmark {  // a 3-D point and its noisy observations
  Eigen::Vector3d world;
  std::vector<int> frames;                 // observing frames
  std::vector<Eigen::Vector3d> rays;       // normalized-plane observations (with noise)
};

struct Window {
  static constexpr int kFrames = 12;  // frames 0..10 = first window, 1..11 = second window
  double pose[kFrames][7];
  double speed_bias[kFrames][9];
  double extrinsic[7];
  std::vector<SimulatedLandmark> features;
  std::vector<std::shared_ptr<ImuFactor>> imu;  // imu[k]: frame k -> k + 1
  PoseManifold manifold;
  std::vector<double> saved;

  Window() {
    const testing_support::SmoothTrajectory trajectory =
        testing_support::SmoothTrajectory().scaled(2.0, 2.0);
    const Eigen::Vector3d ba(0.05, -0.03, 0.08), bg(0.01, -0.02, 0.005);
    std::mt19937 rng(3);
    std::normal_distribution<double> pixel(0.0, 1.0 / 460.0);
    std::uniform_real_distribution<double> uniform(-1.0, 1.0);
    const Eigen::Quaterniond q_bc = expQuaternion(Eigen::Vector3d(-1.2, 1.2, -1.2));
    const Eigen::Vector3d t_bc(0.02, -0.06, 0.01);
    writePose(t_bc, q_bc, extrinsic);
    std::vector<testing_support::MotionState> truth;
    for (int k = 0; k < kFrames; ++k) truth.push_back(trajectory.at(0.1 * k));
    // IMU factors.
    for (int k = 0; k + 1 < kFrames; ++k) {
      Eigen::Vector3d acc, gyr;
      trajectory.imu(0.1 * k, kGravity, ba, bg, &acc, &gyr);
      ImuPreintegration pre(acc, gyr, ba, bg, ImuNoise(), kGravity);
      for (int i = 1; i <= 20; ++i) {
        trajectory.imu(0.1 * k + 0.005 * i, kGravity, ba, bg, &acc, &gyr);
        pre.push(0.005, acc, gyr);
      }
      imu.push_back(std::make_shared<ImuFactor>(pre));
    }
    // Features: points 3-8 m in front of the camera at random frames, kept where they project
    // inside a 60 deg field of view.
    for (int f = 0; f < 400 && features.size() < 150; ++f) {
      const int birth = f % (kFrames - 2);
      const Eigen::Quaterniond Qc = truth[birth].q * q_bc;
      const Eigen::Vector3d Pc = truth[birth].q * t_bc + truth[birth].p;
      const Eigen::Vector3d dir(0.6 * uniform(rng), 0.45 * uniform(rng), 1.0);
      SimulatedLandmark feature;
      feature.world = Qc * (dir * (5.5 + 2.5 * uniform(rng))) + Pc;
      for (int k = birth; k < kFrames; ++k) {
        const Eigen::Vector3d pc =
            q_bc.conjugate() * (truth[k].q.conjugate() * (feature.world - truth[k].p) - t_bc);
        if (pc.z() < 0.5 || std::abs(pc.x() / pc.z()) > 0.6 || std::abs(pc.y() / pc.z()) > 0.45) break;
        feature.frames.push_back(k);
        feature.rays.push_back(Eigen::Vector3d(pc.x() / pc.z() + pixel(rng), pc.y() / pc.z() + pixel(rng), 1.0));
      }
      if (feature.frames.size() >= 3) features.push_back(feature);
    }
    // Initial guess: truth moved a little.
    for (int k = 0; k < kFrames; ++k) {
      Eigen::Matrix<double, 6, 1> d;
      d << 0.02 * Eigen::Vector3d(uniform(rng), uniform(rng), uniform(rng)),
          0.01 * Eigen::Vector3d(uniform(rng), uniform(rng), uniform(rng));
      double exact[7];
      writePose(truth[k].p, truth[k].q, exact);
      manifold.Plus(exact, d.data(), pose[k]);
      Eigen::Map<Eigen::Matrix<double, 9, 1>>{speed_bias[k]} << truth[k].v + 0.02 * Eigen::Vector3d::Ones(), ba, bg;
    }
  }

  // Inverse depth of `feature` in its first observation at or after `first_frame`, from the truth
  // with 10 % error (what triangulation would give).
  static double initialInverseDepth(const SimulatedLandmark& feature, size_t obs,
                                    const double* extrinsic_block,
                                    const testing_support::SmoothTrajectory& trajectory) {
    const auto s = trajectory.at(0.1 * feature.frames[obs]);
    const Eigen::Map<const Eigen::Vector3d> t_bc(extrinsic_block);
    const Eigen::Map<const Eigen::Quaterniond> q_bc(extrinsic_block + 3);
    const Eigen::Vector3d pc = q_bc.conjugate() * (s.q.conjugate() * (feature.world - s.p) - t_bc);
    return 1.1 / pc.z();
  }
};

void runWindowBenchmark(int repetitions) {
  Window w;
  const testing_support::SmoothTrajectory trajectory = testing_support::SmoothTrajectory().scaled(2.0, 2.0);
  auto cauchy = std::make_shared<ceres::CauchyLoss>(1.0);
  ProjectionOptions projection_options;

  // Window A = frames 0..10 (frame 0 held fixed as the gauge); then marginalize frame 0.
  std::vector<std::array<double, 1>> depth_a(w.features.size());
  std::vector<std::shared_ptr<ProjectionFactor>> visual_a;
  struct VisualTerm { size_t feature; int frame_i, frame_j; std::shared_ptr<ProjectionFactor> factor; };
  std::vector<VisualTerm> terms_a;
  for (size_t f = 0; f < w.features.size(); ++f) {
    const SimulatedLandmark& feature = w.features[f];
    if (feature.frames[0] > 10) continue;
    depth_a[f][0] = Window::initialInverseDepth(feature, 0, w.extrinsic, trajectory);
    for (size_t o = 1; o < feature.frames.size() && feature.frames[o] <= 10; ++o) {
      terms_a.push_back({f, feature.frames[0], feature.frames[o],
                         std::make_shared<ProjectionFactor>(feature.rays[0], feature.rays[o], projection_options)});
    }
  }
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_SCHUR;
  solver_options.trust_region_strategy_type = ceres::DOGLEG;
  solver_options.max_num_iterations = 8;
  solver_options.num_threads = 1;
  {
    ceres::Problem problem(problem_options);
    for (int k = 0; k <= 10; ++k) problem.AddParameterBlock(w.pose[k], 7, &w.manifold);
    problem.AddParameterBlock(w.extrinsic, 7, &w.manifold);
    problem.SetParameterBlockConstant(w.pose[0]);
    problem.SetParameterBlockConstant(w.extrinsic);
    for (int k = 0; k < 10; ++k)
      problem.AddResidualBlock(w.imu[k].get(), nullptr, w.pose[k], w.speed_bias[k], w.pose[k + 1], w.speed_bias[k + 1]);
    for (const VisualTerm& t : terms_a)
      problem.AddResidualBlock(t.factor.get(), cauchy.get(), w.pose[t.frame_i], w.pose[t.frame_j], w.extrinsic, depth_a[t.feature].data());
    ceres::Solver::Summary summary;
    ceres::Solve(solver_options, &problem, &summary);
  }
  // Marginalize frame 0: its IMU factor and the visual factors of features anchored in it.
  std::vector<double> marginalize_ms;
  std::shared_ptr<MarginalizationInfo> info;
  for (int rep = 0; rep < repetitions; ++rep) {
    auto candidate = std::make_shared<MarginalizationInfo>(2);
    candidate->addResidualBlock(w.imu[0], nullptr, {w.pose[0], w.speed_bias[0], w.pose[1], w.speed_bias[1]}, {0, 1});
    for (const VisualTerm& t : terms_a) {
      if (t.frame_i != 0) continue;
      candidate->addResidualBlock(t.factor, cauchy, {w.pose[0], w.pose[t.frame_j], w.extrinsic, depth_a[t.feature].data()}, {0, 3});
    }
    const auto start = Clock::now();
    candidate->marginalize();
    marginalize_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
    info = candidate;
  }
  const auto prior = std::make_shared<MarginalizationFactor>(*info);

  // Window B = frames 1..11 with the prior: the per-frame solve of the running estimator.
  std::vector<std::array<double, 1>> depth_b(w.features.size());
  std::vector<VisualTerm> terms_b;
  for (size_t f = 0; f < w.features.size(); ++f) {
    const SimulatedLandmark& feature = w.features[f];
    size_t first = 0;
    while (first < feature.frames.size() && feature.frames[first] < 1) ++first;
    if (feature.frames.size() - first < 2) continue;
    depth_b[f][0] = Window::initialInverseDepth(feature, first, w.extrinsic, trajectory);
    for (size_t o = first + 1; o < feature.frames.size(); ++o) {
      terms_b.push_back({f, feature.frames[first], feature.frames[o],
                         std::make_shared<ProjectionFactor>(feature.rays[first], feature.rays[o], projection_options)});
    }
  }
  // Save window B's initial values so every repetition starts from the same state.
  std::vector<double*> blocks;
  std::vector<int> sizes;
  for (int k = 1; k < Window::kFrames; ++k) {
    blocks.push_back(w.pose[k]);
    sizes.push_back(7);
    blocks.push_back(w.speed_bias[k]);
    sizes.push_back(9);
  }
  for (auto& d : depth_b) {
    blocks.push_back(d.data());
    sizes.push_back(1);
  }
  std::vector<std::vector<double>> initial;
  for (size_t b = 0; b < blocks.size(); ++b) initial.emplace_back(blocks[b], blocks[b] + sizes[b]);

  for (int threads : {1, 2}) {
    std::vector<double> solve_ms;
    ceres::Solver::Summary last;
    for (int rep = 0; rep < repetitions; ++rep) {
      for (size_t b = 0; b < blocks.size(); ++b) std::copy(initial[b].begin(), initial[b].end(), blocks[b]);
      const auto start = Clock::now();
      ceres::Problem problem(problem_options);
      for (int k = 1; k < Window::kFrames; ++k) problem.AddParameterBlock(w.pose[k], 7, &w.manifold);
      problem.AddParameterBlock(w.extrinsic, 7, &w.manifold);
      problem.SetParameterBlockConstant(w.extrinsic);
      problem.AddResidualBlock(prior.get(), nullptr, info->keptParameterBlocks());
      for (int k = 1; k + 1 < Window::kFrames; ++k)
        problem.AddResidualBlock(w.imu[k].get(), nullptr, w.pose[k], w.speed_bias[k], w.pose[k + 1], w.speed_bias[k + 1]);
      for (const VisualTerm& t : terms_b)
        problem.AddResidualBlock(t.factor.get(), cauchy.get(), w.pose[t.frame_i], w.pose[t.frame_j], w.extrinsic, depth_b[t.feature].data());
      ceres::Solver::Options options = solver_options;
      options.num_threads = threads;
      ceres::Solve(options, &problem, &last);
      solve_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
    }
    std::printf("| window solve (11 frames, %zu features, %zu visual factors, prior %d dims), %d thread%s | "
                "%.2f ms | %d iterations, cost %.3g -> %.3g |\n",
                w.features.size(), terms_b.size(), info->keptTangentSize(), threads, threads > 1 ? "s" : "",
                median(solve_ms), static_cast<int>(last.iterations.size()) - 1, last.initial_cost, last.final_cost);
  }
  {
    // The same window with the specialized solver (the estimator's default).
    std::vector<double> solve_ms;
    SchurDoglegSummary last;
    for (int rep = 0; rep < repetitions; ++rep) {
      for (size_t b = 0; b < blocks.size(); ++b) std::copy(initial[b].begin(), initial[b].end(), blocks[b]);
      const auto start = Clock::now();
      SchurDoglegSolver solver;
      for (int k = 1; k < Window::kFrames; ++k) {
        solver.addParameterBlock(w.pose[k], 7, &w.manifold);
        solver.addParameterBlock(w.speed_bias[k], 9);
      }
      solver.addParameterBlock(w.extrinsic, 7, &w.manifold);
      solver.setParameterBlockConstant(w.extrinsic);
      for (auto& d : depth_b) {
        if (std::any_of(terms_b.begin(), terms_b.end(),
                        [&](const VisualTerm& t) { return depth_b[t.feature].data() == d.data(); })) {
          solver.addEliminatedBlock(d.data());
        }
      }
      solver.addResidualBlock(prior.get(), nullptr, info->keptParameterBlocks());
      for (int k = 1; k + 1 < Window::kFrames; ++k)
        solver.addResidualBlock(w.imu[k].get(), nullptr, {w.pose[k], w.speed_bias[k], w.pose[k + 1], w.speed_bias[k + 1]});
      for (const VisualTerm& t : terms_b)
        solver.addResidualBlock(t.factor.get(), cauchy.get(), {w.pose[t.frame_i], w.pose[t.frame_j], w.extrinsic, depth_b[t.feature].data()});
      SchurDoglegOptions options;
      options.max_iterations = solver_options.max_num_iterations;
      last = solver.solve(options);
      solve_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
    }
    std::printf("| window solve, same window, SchurDoglegSolver (window_solver: schur_dogleg) | "
                "%.2f ms | %d iterations, cost %.3g -> %.3g |\n",
                median(solve_ms), last.iterations, last.initial_cost, last.final_cost);
  }
  std::printf("| marginalization of frame 0 (%d residual blocks, drop %d / keep %d dims, 2 threads) | %.2f ms | |\n",
              info->numResidualBlocks(), info->droppedTangentSize(), info->keptTangentSize(), median(marginalize_ms));

  // Per-call factor costs at window B's state.
  const int calls = 200000;
  double r15[15], j15x7a[105], j15x9a[135], j15x7b[105], j15x9b[135];
  double* imu_jac[4] = {j15x7a, j15x9a, j15x7b, j15x9b};
  const double* imu_params[4] = {w.pose[1], w.speed_bias[1], w.pose[2], w.speed_bias[2]};
  const double imu_ns = nanosecondsPerCall([&] { w.imu[1]->Evaluate(imu_params, r15, imu_jac); }, calls);
  double r2[2], j2x7a[14], j2x7b[14], j2x7c[14], j2x1[2], j2x1b[2];
  double* vis_jac[5] = {j2x7a, j2x7b, j2x7c, j2x1, j2x1b};
  const VisualTerm& t = terms_b.front();
  const double* vis_params[5] = {w.pose[t.frame_i], w.pose[t.frame_j], w.extrinsic, depth_b[t.feature].data(), nullptr};
  ProjectionOptions plane_options;
  plane_options.residual = ProjectionResidual::kNormalizedPlane;
  const ProjectionFactor plane(t.factor->rayI(), t.factor->rayJ(), plane_options);
  TimedObservation oi, oj;
  oi.ray = t.factor->rayI();
  oj.ray = t.factor->rayJ();
  const ProjectionTdFactor timed(oi, oj);
  double td = 0.0;
  const double* td_params[5] = {vis_params[0], vis_params[1], vis_params[2], vis_params[3], &td};
  const double sphere_ns = nanosecondsPerCall([&] { t.factor->Evaluate(vis_params, r2, vis_jac); }, calls);
  const double plane_ns = nanosecondsPerCall([&] { plane.Evaluate(vis_params, r2, vis_jac); }, calls);
  const double td_ns = nanosecondsPerCall([&] { timed.Evaluate(td_params, r2, vis_jac); }, calls);
  const std::vector<double*> prior_blocks = info->keptParameterBlocks();
  std::vector<std::vector<double>> prior_jac_storage;
  std::vector<double*> prior_jac;
  for (const auto& kept : info->keptBlocks()) {
    prior_jac_storage.emplace_back(static_cast<size_t>(info->keptTangentSize()) * kept.size);
    prior_jac.push_back(prior_jac_storage.back().data());
  }
  std::vector<double> prior_r(info->keptTangentSize());
  const double prior_ns = nanosecondsPerCall(
      [&] { prior->Evaluate(prior_blocks.data(), prior_r.data(), prior_jac.data()); }, calls / 100);
  std::printf("| ImuFactor::Evaluate with all Jacobians | %.0f ns | |\n", imu_ns);
  std::printf("| ProjectionFactor::Evaluate (unit sphere) with all Jacobians | %.0f ns | |\n", sphere_ns);
  std::printf("| ProjectionFactor::Evaluate (normalized plane) with all Jacobians | %.0f ns | |\n", plane_ns);
  std::printf("| ProjectionTdFactor::Evaluate (unit sphere) with all Jacobians | %.0f ns | |\n", td_ns);
  std::printf("| MarginalizationFactor::Evaluate (%d dims, %zu blocks) with all Jacobians | %.0f ns | |\n",
              info->keptTangentSize(), prior_blocks.size(), prior_ns);

  // Preintegration: one push (mid-point step + Jacobian + covariance).
  Eigen::Vector3d acc(0.1, 0.2, 9.8), gyr(0.01, -0.02, 0.03);
  ImuPreintegration pre(acc, gyr, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), ImuNoise(), kGravity);
  const double push_ns = nanosecondsPerCall([&] { pre.push(0.005, acc, gyr); }, calls);
  std::printf("| ImuPreintegration::push (one 200 Hz sample) | %.0f ns | |\n", push_ns);
}

// The window solver's reduced camera system: 11 frames x 15 + extrinsic 6 + time offset 1.
void runCholeskyBenchmark(int repetitions) {
  const int n = 172;
  std::srand(1);
  const Eigen::MatrixXd J = Eigen::MatrixXd::Random(n + 10, n);
  const Eigen::MatrixXd A = J.transpose() * J + Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd work(n, n);
  const int calls = 50 * repetitions;
  const double eigen_ns = nanosecondsPerCall(
      [&] {
        work = A;
        const Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>, Eigen::Upper> llt(work);
      },
      calls);
  const double baseline_ns = nanosecondsPerCall(
      [&] {
        work = A;
        dense_cholesky::factorizeUpperBaseline(work.data(), n, n);
      },
      calls);
  std::printf("| Cholesky of the %d x %d reduced system, Eigen LLT (copy included) | %.1f us | |\n", n,
              n, eigen_ns / 1e3);
  std::printf("| the same, dense_cholesky baseline (SSE2) | %.1f us | |\n", baseline_ns / 1e3);
  if (simd::hasAvx2Fma()) {
    const double avx_ns = nanosecondsPerCall(
        [&] {
          work = A;
          dense_cholesky::factorizeUpperAvx2Fma(work.data(), n, n);
        },
        calls);
    std::printf("| the same, dense_cholesky AVX2 + FMA (this CPU's choice) | %.1f us | |\n",
                avx_ns / 1e3);
  }
}

}  // namespace
}  // namespace vins_estimator

int main(int argc, char** argv) {
  const int repetitions = argc > 1 ? std::max(1, std::atoi(argv[1])) : 20;
  std::printf("| what | median time | notes |\n|---|---|---|\n");
  vins_estimator::runWindowBenchmark(repetitions);
  vins_estimator::runCholeskyBenchmark(repetitions);
  return 0;
}
