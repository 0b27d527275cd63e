// The window solve evaluates every factor many times per frame: Evaluate must not allocate.
#include "vins_estimator/factor/imu_factor.h"
#include "vins_estimator/factor/marginalization_factor.h"
#include "vins_estimator/factor/projection_factor.h"
#include "vins_estimator/factor/projection_td_factor.h"
#include "vins_estimator/marginalization.h"

#include "random_state.h"

#include <gtest/gtest.h>
#include <vins_test/allocation_counter.h>

#include <memory>

namespace vins_estimator {
namespace {

TEST(Factors, EvaluateDoesNotAllocate) {
  const Eigen::Vector3d g(0.0, 0.0, 9.81);
  testing_support::RandomState random(9);
  ImuPreintegration pre(g, Eigen::Vector3d(0.1, 0.0, 0.0), Eigen::Vector3d::Zero(),
                        Eigen::Vector3d::Zero(), ImuNoise(), g);
  for (int k = 0; k < 20; ++k) pre.push(0.005, g + random.vector(0.5), random.vector(0.3));
  const ImuFactor imu(pre);
  const ProjectionFactor sphere(Eigen::Vector3d(0.1, 0.2, 1.0), Eigen::Vector3d(0.15, 0.18, 1.0));
  ProjectionOptions plane_options;
  plane_options.residual = ProjectionResidual::kNormalizedPlane;
  const ProjectionFactor plane(Eigen::Vector3d(0.1, 0.2, 1.0), Eigen::Vector3d(0.15, 0.18, 1.0),
                               plane_options);
  TimedObservation oi, oj;
  oi.ray = Eigen::Vector3d(0.1, 0.2, 1.0);
  oj.ray = Eigen::Vector3d(0.15, 0.18, 1.0);
  oi.velocity = oj.velocity = Eigen::Vector3d(0.1, -0.1, 0.0);
  const ProjectionTdFactor timed(oi, oj);

  double pose_i[7], pose_j[7], extrinsic[7], speed_bias_i[9] = {0}, speed_bias_j[9] = {0};
  double inverse_depth = 0.2, td = 0.001;
  random.pose(0.2, 0.2, pose_i);
  random.pose(0.2, 0.2, pose_j);
  random.pose(0.05, 0.1, extrinsic);
  // A prior over the pose and speed-bias blocks (from marginalizing the IMU factor's frame i).
  MarginalizationInfo info(2);
  info.addResidualBlock(std::make_shared<ImuFactor>(pre), nullptr,
                        {pose_i, speed_bias_i, pose_j, speed_bias_j}, {0, 1});
  info.marginalize();
  const MarginalizationFactor prior(info);

  double residual[15], j0[15 * 9], j1[15 * 9], j2[15 * 9], j3[15 * 9], j4[15 * 9];
  double* jacobians[5] = {j0, j1, j2, j3, j4};
  const double* imu_params[4] = {pose_i, speed_bias_i, pose_j, speed_bias_j};
  const double* visual_params[5] = {pose_i, pose_j, extrinsic, &inverse_depth, &td};
  const double* prior_params[2] = {pose_j, speed_bias_j};
  const long before = vins_test::heapAllocations();
  bool ok = true;
  for (int k = 0; k < 100; ++k) {
    ok &= imu.Evaluate(imu_params, residual, jacobians);
    ok &= sphere.Evaluate(visual_params, residual, jacobians);
    ok &= plane.Evaluate(visual_params, residual, jacobians);
    ok &= timed.Evaluate(visual_params, residual, jacobians);
    ok &= prior.Evaluate(prior_params, residual, jacobians);
  }
  const long allocations = vins_test::heapAllocations() - before;
  std::printf("  figure: heap allocations in 500 factor evaluations = %ld (threshold 0)\n", allocations);
  EXPECT_TRUE(ok);
  EXPECT_EQ(allocations, 0);
  // The counter is live: building a factor does allocate (the preintegration copy).
  const long before_copy = vins_test::heapAllocations();
  const ImuFactor copy(pre);
  EXPECT_GT(vins_test::heapAllocations() - before_copy, 0);
}

}  // namespace
}  // namespace vins_estimator
