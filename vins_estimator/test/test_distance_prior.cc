// The distance prior that carries an initialization's scale from frames before the window
// (factor/distance_prior_factor.h, WindowOptimizer::setDistancePrior).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <stdexcept>

#include <Eigen/Geometry>

#include "numeric_jacobian.h"
#include "random_state.h"
#include "vins_estimator/factor/distance_prior_factor.h"
#include "vins_estimator/window_optimizer.h"
#include "vins_estimator/window_size.h"

namespace vins_estimator {
namespace {

TEST(DistancePriorFactor, ResidualIsTheWhitenedDistanceError) {
  double pose_a[kPoseSize], pose_b[kPoseSize];
  testing_support::writePose(Eigen::Vector3d(1.0, 2.0, 3.0), Eigen::Quaterniond::Identity(), pose_a);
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

}  // namespace
}  // namespace vins_estimator
