#include "benchmark_publisher/ground_truth_trajectory.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "benchmark_publisher/ground_truth_loader.h"
#include "test_utils.h"

namespace benchmark_publisher {
namespace {

GroundTruthSample sampleAt(double time, const Eigen::Vector3d& position, double yaw) {
  GroundTruthSample sample;
  sample.time = time;
  sample.position = position;
  sample.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return sample;
}

GroundTruthTrajectory twoSampleTrajectory() {
  return GroundTruthTrajectory(
      {sampleAt(10.0, Eigen::Vector3d(0, 0, 0), 0.0), sampleAt(10.1, Eigen::Vector3d(1, 2, -1), 0.4)},
      false);
}

TEST(GroundTruthTrajectory, InterpolatesPositionAndOrientation) {
  const GroundTruthTrajectory trajectory = twoSampleTrajectory();
  const LookupResult result = trajectory.lookup(10.025, 0.05);
  ASSERT_EQ(result.status, LookupStatus::kFound);
  const double position_error =
      (result.sample.position - Eigen::Vector3d(0.25, 0.5, -0.25)).norm();
  const double yaw_error = result.sample.orientation.angularDistance(
      Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ())));
  std::printf("  figure: interpolation error = %.2e m, %.2e rad (threshold 1e-12)\n",
              position_error, yaw_error);
  EXPECT_LT(position_error, 1e-12);
  EXPECT_LT(yaw_error, 1e-12);
  EXPECT_DOUBLE_EQ(result.sample.time, 10.025);
  EXPECT_NEAR(result.nearest_sample_distance, 0.025, 1e-12);
}

TEST(GroundTruthTrajectory, DifferentiatesVelocityWithoutMeasuredOne) {
  std::vector<GroundTruthSample> samples;
  const Eigen::Vector3d velocity(0.3, -0.2, 0.1);
  for (int i = 0; i < 5; ++i) samples.push_back(sampleAt(0.005 * i, velocity * 0.005 * i, 0.0));
  const GroundTruthTrajectory trajectory(samples, false);
  const double error = (trajectory.lookup(0.0123, 0.01).sample.velocity - velocity).norm();
  std::printf("  figure: differentiated velocity error = %.2e m/s (threshold 1e-9)\n", error);
  EXPECT_LT(error, 1e-9);
}

TEST(GroundTruthTrajectory, KeepsMeasuredVelocity) {
  std::vector<GroundTruthSample> samples{sampleAt(0.0, Eigen::Vector3d::Zero(), 0.0),
                                         sampleAt(1.0, Eigen::Vector3d::Zero(), 0.0)};
  samples[0].velocity = Eigen::Vector3d(1, 0, 0);
  samples[1].velocity = Eigen::Vector3d(3, 0, 0);
  const GroundTruthTrajectory trajectory(samples, true);
  EXPECT_NEAR(trajectory.lookup(0.5, 0.6).sample.velocity.x(), 2.0, 1e-12);
}

TEST(GroundTruthTrajectory, ReportsStampsOutsideTheRangeOrInGaps) {
  const GroundTruthTrajectory trajectory = twoSampleTrajectory();
  EXPECT_EQ(trajectory.lookup(9.0, 0.05).status, LookupStatus::kBeforeStart);
  EXPECT_EQ(trajectory.lookup(11.0, 0.05).status, LookupStatus::kAfterEnd);
  EXPECT_EQ(trajectory.lookup(10.05, 0.01).status, LookupStatus::kInGap);
  EXPECT_EQ(trajectory.lookup(std::numeric_limits<double>::quiet_NaN(), 0.05).status,
            LookupStatus::kInGap);
  // Within the tolerance of an end: that end sample, at the requested time.
  const LookupResult before = trajectory.lookup(9.99, 0.05);
  ASSERT_EQ(before.status, LookupStatus::kFound);
  EXPECT_EQ(before.sample.position, Eigen::Vector3d::Zero());
  EXPECT_DOUBLE_EQ(before.sample.time, 9.99);
  ASSERT_EQ(trajectory.lookup(10.12, 0.05).status, LookupStatus::kFound);
}

TEST(GroundTruthTrajectory, RejectsEmptyOrUnsortedSamples) {
  EXPECT_THROW(GroundTruthTrajectory({}, false), std::invalid_argument);
  EXPECT_THROW(GroundTruthTrajectory({sampleAt(1.0, Eigen::Vector3d::Zero(), 0.0),
                                      sampleAt(1.0, Eigen::Vector3d::Zero(), 0.0)},
                                     false),
               std::invalid_argument);
}

// Real 200 Hz motion: interpolating the even samples must predict the odd ones closely.
TEST(GroundTruthTrajectory, RealTrajectoryInterpolatesSkippedSamples) {
  const std::string path = test::groundTruthDir() + "/V1_02_medium.csv";
  if (!test::fileExists(path)) GTEST_SKIP() << "real ground truth not found: " << path;
  const GroundTruthFile file = loadGroundTruthFile(path);
  std::vector<GroundTruthSample> even;
  for (std::size_t i = 0; i < file.samples.size(); i += 2) even.push_back(file.samples[i]);
  const GroundTruthTrajectory trajectory(even, file.has_velocity);
  double max_position = 0.0, max_angle = 0.0;
  for (std::size_t i = 1; i + 1 < file.samples.size(); i += 2) {
    const LookupResult result = trajectory.lookup(file.samples[i].time, 0.01);
    ASSERT_EQ(result.status, LookupStatus::kFound) << "sample " << i;
    max_position = std::max(max_position, (result.sample.position - file.samples[i].position).norm());
    max_angle = std::max(max_angle,
                         result.sample.orientation.angularDistance(file.samples[i].orientation));
  }
  std::printf("  figure: V1_02_medium 100 Hz -> 200 Hz interpolation max error = %.2e m "
              "(threshold 1e-3), %.2e rad (threshold 2e-3)\n", max_position, max_angle);
  EXPECT_LT(max_position, 1e-3);
  EXPECT_LT(max_angle, 2e-3);
}

}  // namespace
}  // namespace benchmark_publisher
