// The distance prior that carries an initialization's scale from frames before the window
// (factor/distance_prior_factor.h, WindowOptimizer::setDistancePrior).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <random>
#include <stdexcept>

#include <Eigen/Geometry>

#include "numeric_jacobian.h"
#include "random_state.h"
#include "simulated_window.h"
#include "vins_estimator/factor/distance_prior_factor.h"
#include "vins_estimator/feature_manager.h"
#include "vins_estimator/sliding_window.h"
#include "vins_estimator/window_optimizer.h"
#include "vins_estimator/window_size.h"

namespace vins_estimator {
namespace {

TEST(DistancePriorFactor, ResidualIsTheWhitenedDistanceError) {
  double pose_a[kPoseSize], pose_b[kPoseSize];
  testing_support::writePose(Eigen::Vector3d(1.0, 2.0, 3.0), Eigen::Quaterniond::Identity(),
                             pose_a);
  testing_support::writePose(Eigen::Vector3d(4.0, 6.0, 3.0),
                             Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ())),
                             pose_b);
  const DistancePriorFactor factor(4.5, 0.25);  // true distance 5
  const double* parameters[] = {pose_a, pose_b};
  double residual = 0.0;
  ASSERT_TRUE(factor.Evaluate(parameters, &residual, nullptr));
  EXPECT_NEAR(residual, (5.0 - 4.5) / 0.25, 1e-12);
}

TEST(DistancePriorFactor, AnalyticJacobiansMatchNumeric) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    double pose_a[kPoseSize], pose_b[kPoseSize];
    for (double* pose : {pose_a, pose_b}) {
      const Eigen::Quaterniond q(Eigen::AngleAxisd(
          3.0 * u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized()));
      testing_support::writePose(Eigen::Vector3d(u(rng), u(rng), u(rng)), q, pose);
    }
    const DistancePriorFactor factor(0.5 + std::abs(u(rng)), 0.05);
    const std::vector<double*> blocks = {pose_a, pose_b};
    const double error = testing_support::maxRelativeJacobianError(
        testing_support::analyticTangentJacobians(factor, blocks),
        testing_support::numericTangentJacobians(factor, blocks));
    worst = std::max(worst, error);
    EXPECT_LT(error, 1e-6) << "trial " << trial;
  }
  std::printf("  figure: distance prior Jacobian, worst relative error vs numeric = %.1e "
              "(threshold 1e-6)\n", worst);
}

TEST(DistancePriorFactor, RejectsBadValues) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(DistancePriorFactor(0.0, 0.1), std::invalid_argument);
  EXPECT_THROW(DistancePriorFactor(-1.0, 0.1), std::invalid_argument);
  EXPECT_THROW(DistancePriorFactor(nan, 0.1), std::invalid_argument);
  EXPECT_THROW(DistancePriorFactor(1.0, 0.0), std::invalid_argument);
  EXPECT_THROW(DistancePriorFactor(1.0, nan), std::invalid_argument);
  EXPECT_NO_THROW(DistancePriorFactor(1.0, 0.05));
}

// The prior sits on frame 0 and a keyframe that leaves the window only as the oldest: frame
// kWindowSize - 1 is the one a non-keyframe replaces.
TEST(WindowOptimizerDistancePrior, AcceptsOnlyKeyframesThatLeaveAsTheOldest) {
  WindowOptimizer optimizer{WindowOptimizerOptions()};
  DistancePrior prior;
  prior.distance = 1.0;
  prior.relative_sigma = 0.04;
  for (const int frame : {-1, 0, kWindowSize - 1, kWindowSize}) {
    prior.frame = frame;
    EXPECT_THROW(optimizer.setDistancePrior(prior), std::invalid_argument) << "frame " << frame;
  }
  prior.frame = kWindowSize - 2;
  EXPECT_NO_THROW(optimizer.setDistancePrior(prior));
  prior.frame = 1;
  prior.relative_sigma = 0.0;
  EXPECT_THROW(optimizer.setDistancePrior(prior), std::invalid_argument);
  prior.relative_sigma = std::numeric_limits<double>::infinity();
  EXPECT_THROW(optimizer.setDistancePrior(prior), std::invalid_argument);
  prior.relative_sigma = 0.04;
  prior.distance = 0.0;
  EXPECT_THROW(optimizer.setDistancePrior(prior), std::invalid_argument);
}

// A full window of a noise-free simulated flight at its true states, solved once.
struct SolvedWindow {
  double distance = 0.0;  // from frame 0 to `frame` after the solve
  double true_distance = 0.0;
};

SolvedWindow solveSimulatedWindow(const std::optional<double>& held_ratio, int frame) {
  const testing::SimulatedWindow sim = testing::simulateWindow(testing::SimulationOptions());
  SlidingWindow window(ImuNoise(), sim.options.g_norm);
  FeatureManager features;
  for (int k = 0; k < kWindowFrames; ++k) {
    if (k == 0) {
      window.startFirstFrame(sim.frames[0].time);
    } else {
      ImuSample begin, end;
      begin.t = sim.frames[k - 1].time;
      end.t = sim.frames[k].time;
      window.addFrame(sim.frames[k].time, {begin, end});
      *window.preintegration(k) = *sim.preintegrations[k];  // the simulation's 200 Hz samples
    }
    BodyState& state = window.frame(k);
    state.R = sim.frames[k].R_wb;
    state.p = sim.frames[k].p_wb;
    state.v = sim.frames[k].v_wb;
    features.addFeaturesCheckParallax(k, sim.frames[k].features, 0.0);
  }
  Eigen::Matrix3d R_bc = sim.R_bc;
  Eigen::Vector3d t_bc = sim.t_bc;
  double td = 0.0;
  features.triangulate(window.cameraPoses(R_bc, t_bc));

  SolvedWindow solved;
  solved.true_distance = (sim.frames[frame].p_wb - sim.frames[0].p_wb).norm();
  WindowOptimizerOptions options;
  options.max_solver_time = 0.0;  // deterministic
  WindowOptimizer optimizer(options);
  if (held_ratio) {
    DistancePrior prior;
    prior.frame = frame;
    prior.distance = *held_ratio * solved.true_distance;
    prior.relative_sigma = 1e-3;
    optimizer.setDistancePrior(prior);
  }
  const SolveSummary summary = optimizer.optimize(window, features, R_bc, t_bc, td);
  EXPECT_TRUE(summary.usable) << summary.failure;
  solved.distance = (window.frame(frame).p - window.frame(0).p).norm();
  return solved;
}

// The prior enters the solve: held 5 % longer than the truth, the window stretches towards it;
// without it the noise-free window stays at the truth.
TEST(WindowOptimizerDistancePrior, HoldsTheDistanceInTheSolve) {
  const int frame = kWindowSize - 2;
  const SolvedWindow free = solveSimulatedWindow(std::nullopt, frame);
  const SolvedWindow held = solveSimulatedWindow(1.05, frame);
  const double free_ratio = free.distance / free.true_distance;
  const double held_ratio = held.distance / held.true_distance;
  std::printf("  figure: distance frame 0 -> %d over the truth, free / held at 1.05 = "
              "%.4f / %.4f\n", frame, free_ratio, held_ratio);
  EXPECT_NEAR(free_ratio, 1.0, 1e-3);
  EXPECT_GT(held_ratio, 1.02);
  EXPECT_LT(held_ratio, 1.0501);
}

}  // namespace
}  // namespace vins_estimator
