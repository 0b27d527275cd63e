#include "benchmark_publisher/frame_alignment.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>

namespace benchmark_publisher {
namespace {

Eigen::Quaterniond rotationFromEuler(double yaw, double pitch, double roll) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
}

// Ground-truth poses along a curve, and the estimates `transform` makes of them.
std::vector<PosePair> pairsUnder(const RigidTransform& transform, int count,
                                 double position_noise = 0.0, double angle_noise = 0.0) {
  std::mt19937 generator(11);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<PosePair> pairs;
  for (int i = 0; i < count; ++i) {
    PosePair pair;
    pair.ground_truth.position = Eigen::Vector3d(std::cos(0.3 * i), 0.5 * i, 0.1 * std::sin(i));
    pair.ground_truth.orientation = rotationFromEuler(0.2 * i, 0.05 * std::sin(i), 0.1);
    pair.estimate = transform.apply(pair.ground_truth);
    pair.estimate.position += position_noise * Eigen::Vector3d(noise(generator), noise(generator),
                                                               noise(generator));
    const Eigen::Vector3d axis_angle =
        angle_noise * Eigen::Vector3d(noise(generator), noise(generator), noise(generator));
    if (axis_angle.norm() > 0.0) {
      pair.estimate.orientation =
          Eigen::Quaterniond(Eigen::AngleAxisd(axis_angle.norm(), axis_angle.normalized())) *
          pair.estimate.orientation;
    }
    pairs.push_back(pair);
  }
  return pairs;
}

double rotationCost(const std::vector<PosePair>& pairs, const Eigen::Matrix3d& rotation) {
  double cost = 0.0;
  for (const auto& pair : pairs) {
    cost += (rotation * pair.ground_truth.orientation.toRotationMatrix() -
             pair.estimate.orientation.toRotationMatrix()).squaredNorm();
  }
  return cost;
}

double transformError(const RigidTransform& a, const RigidTransform& b) {
  return std::max(a.rotation.angularDistance(b.rotation), (a.translation - b.translation).norm());
}

TEST(FrameAlignment, SinglePairFixesFull6Dof) {
  RigidTransform truth;
  truth.rotation = rotationFromEuler(1.2, -0.3, 0.4);
  truth.translation = Eigen::Vector3d(3, -2, 1);
  const RigidTransform estimated = estimateAlignment(pairsUnder(truth, 1), AlignmentMode::kFull6Dof);
  const double error = transformError(estimated, truth);
  std::printf("  figure: 6-DOF alignment from one pair error = %.2e (threshold 1e-9)\n", error);
  EXPECT_LT(error, 1e-9);
}

TEST(FrameAlignment, YawModeRecoversYawAndTranslation) {
  RigidTransform truth;
  truth.rotation = rotationFromEuler(-2.5, 0.0, 0.0);
  truth.translation = Eigen::Vector3d(-1, 4, 0.3);
  for (int count : {1, 20}) {
    const RigidTransform estimated =
        estimateAlignment(pairsUnder(truth, count), AlignmentMode::kYawAndTranslation);
    const double error = transformError(estimated, truth);
    std::printf("  figure: yaw alignment from %d pairs error = %.2e (threshold 1e-9)\n", count,
                error);
    EXPECT_LT(error, 1e-9);
  }
}

// The closed-form yaw must be the minimiser of the rotation cost: compare with a fine grid.
TEST(FrameAlignment, YawModeMinimisesTheCostWhenRollPitchDisagree) {
  RigidTransform truth;
  truth.rotation = rotationFromEuler(0.7, 0.08, -0.05);  // estimator tilted against the truth
  truth.translation = Eigen::Vector3d(1, 1, 1);
  const auto pairs = pairsUnder(truth, 15, 0.0, 0.02);
  const RigidTransform estimated = estimateAlignment(pairs, AlignmentMode::kYawAndTranslation);
  const Eigen::Vector3d axis = Eigen::AngleAxisd(estimated.rotation).axis();
  EXPECT_NEAR(std::abs(axis.z()), 1.0, 1e-12);  // a pure rotation about z
  double best_grid_cost = std::numeric_limits<double>::infinity();
  for (int step = -18000; step <= 18000; ++step) {
    const double yaw = step * M_PI / 18000.0;
    best_grid_cost = std::min(
        best_grid_cost,
        rotationCost(pairs, Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix()));
  }
  const double excess = rotationCost(pairs, estimated.rotation.toRotationMatrix()) - best_grid_cost;
  std::printf("  figure: closed-form yaw cost minus best grid cost = %.2e (threshold 1e-9)\n",
              excess);
  EXPECT_LE(excess, 1e-9);
}

// 6-DOF with noise: the solution is a minimum of the cost (numeric perturbation check) and
// close to the truth.
TEST(FrameAlignment, Full6DofIsALeastSquaresMinimumUnderNoise) {
  RigidTransform truth;
  truth.rotation = rotationFromEuler(-0.4, 0.2, 0.3);
  truth.translation = Eigen::Vector3d(0.5, -0.5, 2);
  const auto pairs = pairsUnder(truth, 30, 0.01, 0.01);
  const RigidTransform estimated = estimateAlignment(pairs, AlignmentMode::kFull6Dof);
  const Eigen::Matrix3d rotation = estimated.rotation.toRotationMatrix();
  const double cost = rotationCost(pairs, rotation);
  double smallest_increase = std::numeric_limits<double>::infinity();
  for (int axis = 0; axis < 3; ++axis) {
    for (double sign : {-1.0, 1.0}) {
      const Eigen::Matrix3d perturbed =
          Eigen::AngleAxisd(sign * 1e-4, Eigen::Vector3d::Unit(axis)).toRotationMatrix() * rotation;
      smallest_increase = std::min(smallest_increase, rotationCost(pairs, perturbed) - cost);
    }
  }
  // 30 pairs with 0.01 rad noise: the mean rotation is good to ~0.01 / sqrt(30) = 0.002 rad;
  // the translation error is that times the ~7 m distance of the poses from the origin.
  const double rotation_error = estimated.rotation.angularDistance(truth.rotation);
  const double translation_error = (estimated.translation - truth.translation).norm();
  std::printf("  figure: 6-DOF noisy alignment error = %.2e rad (threshold 1e-2), %.2e m "
              "(threshold 0.05); smallest cost increase under 1e-4 rad perturbation = %.2e "
              "(threshold > 0)\n",
              rotation_error, translation_error, smallest_increase);
  EXPECT_GT(smallest_increase, 0.0);
  EXPECT_LT(rotation_error, 1e-2);
  EXPECT_LT(translation_error, 0.05);
}

TEST(FrameAlignment, AppliesRotationToVelocityWithoutTranslation) {
  RigidTransform transform;
  transform.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  transform.translation = Eigen::Vector3d(10, 0, 0);
  GroundTruthSample sample;
  sample.position = Eigen::Vector3d(1, 0, 0);
  sample.velocity = Eigen::Vector3d(1, 0, 0);
  const GroundTruthSample moved = transform.apply(sample);
  EXPECT_LT((moved.position - Eigen::Vector3d(10, 1, 0)).norm(), 1e-12);
  EXPECT_LT((moved.velocity - Eigen::Vector3d(0, 1, 0)).norm(), 1e-12);
}

TEST(FrameAlignment, RejectsEmptyAndUndeterminedInput) {
  EXPECT_THROW(estimateAlignment({}, AlignmentMode::kYawAndTranslation), std::invalid_argument);
  // Relative rotation of 180 deg about x: every yaw fits equally well.
  RigidTransform flip;
  flip.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
  PosePair pair;
  pair.estimate = flip.apply(pair.ground_truth);
  EXPECT_THROW(estimateAlignment({pair}, AlignmentMode::kYawAndTranslation), std::invalid_argument);
  EXPECT_NO_THROW(estimateAlignment({pair}, AlignmentMode::kFull6Dof));
}

}  // namespace
}  // namespace benchmark_publisher
