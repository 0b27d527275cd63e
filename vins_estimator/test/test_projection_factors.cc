// ProjectionFactor and ProjectionTdFactor, both residual types: zero residual at consistent
// states, analytic Jacobians against central differences through the manifold, bad input.
#include "vins_estimator/factor/projection_factor.h"
#include "vins_estimator/factor/projection_td_factor.h"

#include "numeric_jacobian.h"
#include "random_state.h"

#include <camera_model/kannala_brandt_camera.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <limits>

namespace vins_estimator {
namespace {

using testing_support::RandomState;

// A random but valid camera geometry: a world point seen in front of both cameras.
struct Scene {
  double pose_i[7], pose_j[7], extrinsic[7];
  double inverse_depth[1];
  Eigen::Vector3d ray_i, ray_j;  // normalized-plane observations (x, y, 1)
  std::vector<double*> blocks() { return {pose_i, pose_j, extrinsic, inverse_depth}; }
};

Eigen::Vector3d cameraPoint(const double* pose, const double* extrinsic, const Eigen::Vector3d& pw) {
  const Eigen::Map<const Eigen::Vector3d> P(pose), t_bc(extrinsic);
  const Eigen::Map<const Eigen::Quaterniond> Q(pose + 3), q_bc(extrinsic + 3);
  return q_bc.conjugate() * (Q.conjugate() * (pw - P) - t_bc);
}

Scene randomScene(RandomState* random) {
  Scene s;
  testing_support::writePose(random->vector(0.1), random->rotation(M_PI), s.extrinsic);
  for (;;) {
    random->pose(2.0, M_PI, s.pose_i);
    // Camera j close to camera i (a sliding window), looking at a point 2-10 m in front of i.
    const Eigen::Map<const Eigen::Vector3d> Pi(s.pose_i);
    const Eigen::Map<const Eigen::Quaterniond> Qi(s.pose_i + 3);
    testing_support::writePose(Pi + random->vector(0.5), Qi * random->rotation(0.3), s.pose_j);
    const Eigen::Vector3d dir_i(random->uniform(-0.5, 0.5), random->uniform(-0.4, 0.4), 1.0);
    const double depth = random->uniform(2.0, 10.0);
    const Eigen::Map<const Eigen::Vector3d> t_bc(s.extrinsic);
    const Eigen::Map<const Eigen::Quaterniond> q_bc(s.extrinsic + 3);
    const Eigen::Vector3d pw = Qi * (q_bc * (dir_i * depth) + t_bc) + Pi;
    const Eigen::Vector3d pc_j = cameraPoint(s.pose_j, s.extrinsic, pw);
    if (pc_j.z() < 0.5) continue;
    s.ray_i = dir_i;
    s.ray_j = pc_j / pc_j.z();
    s.inverse_depth[0] = 1.0 / depth;
    return s;
  }
}

const char* name(ProjectionResidual type) {
  return type == ProjectionResidual::kUnitSphere ? "unit sphere" : "normalized plane";
}

class ProjectionFactorTest : public ::testing::TestWithParam<ProjectionResidual> {};

TEST_P(ProjectionFactorTest, ZeroResidualAndJacobians) {
  ProjectionOptions options;
  options.residual = GetParam();
  RandomState random(17);
  double worst_residual = 0.0, worst_jacobian = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    Scene s = randomScene(&random);
    const ProjectionFactor factor(s.ray_i, s.ray_j, options);
    worst_residual = std::max(worst_residual, testing_support::evaluateResidual(factor, s.blocks()).norm());
    // Jacobians at a perturbed (non-zero residual) state.
    s.inverse_depth[0] *= random.uniform(0.7, 1.3);
    s.pose_j[0] += 0.05;
    const auto analytic = testing_support::analyticTangentJacobians(factor, s.blocks());
    const auto numeric = testing_support::numericTangentJacobians(factor, s.blocks());
    worst_jacobian = std::max(worst_jacobian, testing_support::maxRelativeJacobianError(analytic, numeric));
  }
  std::printf("  figure: ProjectionFactor (%s) residual at truth = %.2e (threshold 1e-9)\n",
              name(GetParam()), worst_residual);
  std::printf("  figure: ProjectionFactor (%s) max relative Jacobian error = %.2e (threshold 1e-5)\n",
              name(GetParam()), worst_jacobian);
  EXPECT_LT(worst_residual, 1e-9);
  EXPECT_LT(worst_jacobian, 1e-5);
}

// Observations published td_true - td_obs + row_time earlier than the state time: the feature
// moved by velocity * that amount, and the factor must undo it when td = td_true.
TEST_P(ProjectionFactorTest, TimeOffsetZeroResidualAndJacobians) {
  ProjectionOptions options;
  options.residual = GetParam();
  RandomState random(23);
  double worst_residual = 0.0, worst_jacobian = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    Scene s = randomScene(&random);
    double td[1] = {random.uniform(-0.02, 0.02)};
    TimedObservation oi, oj;
    oi.velocity = Eigen::Vector3d(random.uniform(-0.5, 0.5), random.uniform(-0.5, 0.5), 0.0);
    oj.velocity = Eigen::Vector3d(random.uniform(-0.5, 0.5), random.uniform(-0.5, 0.5), 0.0);
    oi.td = random.uniform(-0.02, 0.02);
    oj.td = random.uniform(-0.02, 0.02);
    if (trial % 2 == 1) {  // rolling shutter rows
      oi.row_time = random.uniform(0.0, 0.03);
      oj.row_time = random.uniform(0.0, 0.03);
    }
    oi.ray = s.ray_i + (td[0] - oi.td + oi.row_time) * oi.velocity;
    oj.ray = s.ray_j + (td[0] - oj.td + oj.row_time) * oj.velocity;
    const ProjectionTdFactor factor(oi, oj, options);
    std::vector<double*> blocks = s.blocks();
    blocks.push_back(td);
    worst_residual = std::max(worst_residual, testing_support::evaluateResidual(factor, blocks).norm());
    s.inverse_depth[0] *= random.uniform(0.7, 1.3);
    s.pose_i[1] -= 0.05;
    td[0] += 0.01;
    const auto analytic = testing_support::analyticTangentJacobians(factor, blocks);
    const auto numeric = testing_support::numericTangentJacobians(factor, blocks);
    worst_jacobian = std::max(worst_jacobian, testing_support::maxRelativeJacobianError(analytic, numeric));
  }
  std::printf("  figure: ProjectionTdFactor (%s) residual at truth = %.2e (threshold 1e-9)\n",
              name(GetParam()), worst_residual);
  std::printf("  figure: ProjectionTdFactor (%s) max relative Jacobian error = %.2e (threshold 1e-5)\n",
              name(GetParam()), worst_jacobian);
  EXPECT_LT(worst_residual, 1e-9);
  EXPECT_LT(worst_jacobian, 1e-5);
}

// With zero velocities and td the time-offset factor is the plain factor.
TEST_P(ProjectionFactorTest, TimeOffsetFactorReducesToPlainFactor) {
  ProjectionOptions options;
  options.residual = GetParam();
  RandomState random(29);
  Scene s = randomScene(&random);
  s.pose_i[2] += 0.03;  // non-zero residual
  TimedObservation oi, oj;
  oi.ray = s.ray_i;
  oj.ray = s.ray_j;
  double td[1] = {0.0};
  const ProjectionFactor plain(s.ray_i, s.ray_j, options);
  const ProjectionTdFactor timed(oi, oj, options);
  std::vector<double*> blocks = s.blocks();
  const Eigen::VectorXd r_plain = testing_support::evaluateResidual(plain, blocks);
  blocks.push_back(td);
  const Eigen::VectorXd r_timed = testing_support::evaluateResidual(timed, blocks);
  EXPECT_GT(r_plain.norm(), 1.0);
  EXPECT_LT((r_plain - r_timed).norm(), 1e-12);
}

// Weighted per ray through a fisheye lens (lens_resolution.h): the residual is the uniform one
// with the lens' relative Jacobian at the observed ray applied, and the Jacobians stay exact.
TEST_P(ProjectionFactorTest, LensWeightedResidualAndJacobians) {
  camera_model::KannalaBrandtParameters kb;
  kb.image_width = kb.image_height = 512;
  kb.mu = kb.mv = 191.0;
  kb.u0 = kb.v0 = 256.0;
  kb.k2 = 0.01;
  ProjectionOptions uniform;
  uniform.residual = GetParam();
  ProjectionOptions weighted = uniform;
  weighted.lens = std::make_shared<const LensResolution>(
      std::make_shared<camera_model::KannalaBrandtCamera>(kb));
  RandomState random(31);
  double worst_whitening = 0.0, worst_jacobian = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    Scene s = randomScene(&random);
    s.pose_j[1] += 0.04;  // non-zero residual
    const ProjectionFactor plain(s.ray_i, s.ray_j, uniform);
    const ProjectionFactor factor(s.ray_i, s.ray_j, weighted);
    EXPECT_GT((factor.sqrtInformation() - plain.sqrtInformation()).norm(), 1e-3);
    // The Jacobian computed once per observation (FeatureObservation) gives the same weight.
    const Eigen::Matrix<double, 2, 3> cached = weighted.lens->unitRayJacobian(s.ray_j);
    const ProjectionFactor from_cache(s.ray_i, s.ray_j, weighted, &cached);
    EXPECT_EQ(from_cache.sqrtInformation(), factor.sqrtInformation());
    const Eigen::Vector2d expected = weighted.sqrtInformationAt(s.ray_j, factor.tangentBasis()) *
                                     testing_support::evaluateResidual(plain, s.blocks()) /
                                     uniform.sqrtInformation();
    worst_whitening = std::max(
        worst_whitening, (testing_support::evaluateResidual(factor, s.blocks()) - expected).norm());
    TimedObservation oi, oj;
    oi.ray = s.ray_i;
    oj.ray = s.ray_j;
    oi.velocity = Eigen::Vector3d(0.2, -0.1, 0.0);
    double td[1] = {0.01};
    const ProjectionTdFactor timed(oi, oj, weighted);
    std::vector<double*> blocks = s.blocks();
    const auto analytic = testing_support::analyticTangentJacobians(factor, blocks);
    const auto numeric = testing_support::numericTangentJacobians(factor, blocks);
    worst_jacobian = std::max(worst_jacobian, testing_support::maxRelativeJacobianError(analytic, numeric));
    blocks.push_back(td);
    const auto analytic_td = testing_support::analyticTangentJacobians(timed, blocks);
    const auto numeric_td = testing_support::numericTangentJacobians(timed, blocks);
    worst_jacobian = std::max(worst_jacobian, testing_support::maxRelativeJacobianError(analytic_td, numeric_td));
  }
  std::printf("  figure: lens-weighted factors (%s): residual - weight x uniform residual = %.2e "
              "(threshold 1e-9), max relative Jacobian error = %.2e (threshold 1e-5)\n",
              name(GetParam()), worst_whitening, worst_jacobian);
  EXPECT_LT(worst_whitening, 1e-9);
  EXPECT_LT(worst_jacobian, 1e-5);
}

INSTANTIATE_TEST_SUITE_P(BothResiduals, ProjectionFactorTest,
                         ::testing::Values(ProjectionResidual::kUnitSphere,
                                           ProjectionResidual::kNormalizedPlane));

// The weighting: 1 px of image error at the virtual focal length is 1/1.5 in residual units.
// Ceres passes no Jacobian for constant blocks (the extrinsic, usually); the factors then skip it
// and the other Jacobians must not change.
TEST_P(ProjectionFactorTest, JacobiansWithoutTheExtrinsicAreTheSame) {
  ProjectionOptions options;
  options.residual = GetParam();
  RandomState random(31);
  double max_difference = 0.0;
  for (int trial = 0; trial < 10; ++trial) {
    Scene s = randomScene(&random);
    s.inverse_depth[0] *= 1.2;
    const ProjectionFactor factor(s.ray_i, s.ray_j, options);
    double all[4][14], some[4][14], r_all[2], r_some[2];
    double* all_ptrs[4] = {all[0], all[1], all[2], all[3]};
    double* some_ptrs[4] = {some[0], some[1], nullptr, some[3]};
    ASSERT_TRUE(factor.Evaluate(s.blocks().data(), r_all, all_ptrs));
    ASSERT_TRUE(factor.Evaluate(s.blocks().data(), r_some, some_ptrs));
    EXPECT_EQ(r_all[0], r_some[0]);
    EXPECT_EQ(r_all[1], r_some[1]);
    for (int block : {0, 1}) {
      for (int k = 0; k < 14; ++k) EXPECT_EQ(all[block][k], some[block][k]);
    }
    for (int k = 0; k < 2; ++k) EXPECT_EQ(all[3][k], some[3][k]);
    for (int block : {0, 1}) {
      for (int k = 0; k < 14; ++k) {
        max_difference = std::max(max_difference, std::abs(all[block][k] - some[block][k]));
      }
    }
  }
  std::printf("  figure: ProjectionFactor (%s) Jacobian difference without the extrinsic's = %.1e "
              "(threshold 0: bit-identical)\n",
              name(GetParam()), max_difference);
}

TEST(ProjectionFactor, WeightIsFocalLengthOverPixelSigma) {
  RandomState random(31);
  Scene s = randomScene(&random);
  ProjectionOptions options;
  options.residual = ProjectionResidual::kNormalizedPlane;
  const Eigen::Vector3d shifted = s.ray_j + Eigen::Vector3d(1.0 / options.focal_length, 0.0, 0.0);
  const ProjectionFactor factor(s.ray_i, shifted, options);
  const double r = testing_support::evaluateResidual(factor, s.blocks()).norm();
  std::printf("  figure: residual of a 1 px offset = %.6f (threshold |r - 1/1.5| < 1e-9)\n", r);
  EXPECT_NEAR(r, 1.0 / 1.5, 1e-9);
}

TEST(ProjectionFactor, BadInputAndDegenerateStates) {
  const Eigen::Vector3d ok(0.1, 0.2, 1.0);
  const Eigen::Vector3d nan = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  EXPECT_THROW(ProjectionFactor(nan, ok), std::invalid_argument);
  EXPECT_THROW(ProjectionFactor(ok, Eigen::Vector3d::Zero()), std::invalid_argument);
  ProjectionOptions plane;
  plane.residual = ProjectionResidual::kNormalizedPlane;
  EXPECT_THROW(ProjectionFactor(ok, Eigen::Vector3d(0.1, 0.2, -1.0), plane), std::invalid_argument);
  ProjectionOptions bad_focal;
  bad_focal.focal_length = 0.0;
  EXPECT_THROW(ProjectionFactor(ok, ok, bad_focal), std::invalid_argument);
  TimedObservation bad_timing;
  bad_timing.td = std::numeric_limits<double>::infinity();
  EXPECT_THROW(ProjectionTdFactor(bad_timing, TimedObservation()), std::invalid_argument);

  // Zero inverse depth puts the point at infinity: Evaluate reports failure instead of NaNs.
  RandomState random(37);
  Scene s = randomScene(&random);
  const ProjectionFactor factor(s.ray_i, s.ray_j);
  s.inverse_depth[0] = 0.0;
  double residual[2];
  EXPECT_FALSE(factor.Evaluate(s.blocks().data(), residual, nullptr));
}

}  // namespace
}  // namespace vins_estimator
