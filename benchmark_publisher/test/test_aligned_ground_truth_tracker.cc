#include "benchmark_publisher/aligned_ground_truth_tracker.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "benchmark_publisher/ground_truth_loader.h"
#include "test_utils.h"

namespace benchmark_publisher {
namespace {

// A synthetic 200 Hz ground truth: a tilted circle flown over 20 s.
GroundTruthTrajectory circleTrajectory() {
  std::vector<GroundTruthSample> samples;
  for (int i = 0; i <= 4000; ++i) {
    GroundTruthSample sample;
    sample.time = 1000.0 + 0.005 * i;
    const double angle = 0.3 * (sample.time - 1000.0);
    sample.position = Eigen::Vector3d(2 * std::cos(angle), 2 * std::sin(angle), 1 + 0.2 * std::sin(angle));
    sample.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(angle + M_PI / 2, Eigen::Vector3d::UnitZ()) *
                                            Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()));
    samples.push_back(sample);
  }
  return GroundTruthTrajectory(samples, false);
}

RigidTransform yawTransform() {
  RigidTransform transform;
  transform.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.8, Eigen::Vector3d::UnitZ()));
  transform.translation = Eigen::Vector3d(-3, 1, 0.5);
  return transform;
}

Pose toPose(const GroundTruthSample& sample) { return Pose{sample.position, sample.orientation}; }

AlignedGroundTruthTracker::Options optionsWith(int pose_count, AlignmentMode mode) {
  AlignedGroundTruthTracker::Options options;
  options.alignment_pose_count = pose_count;
  options.alignment_mode = mode;
  return options;
}

TEST(AlignedGroundTruthTracker, PublishesGroundTruthInTheEstimatorFrame) {
  const GroundTruthTrajectory trajectory = circleTrajectory();
  AlignedGroundTruthTracker tracker(trajectory, optionsWith(5, AlignmentMode::kYawAndTranslation));
  const RigidTransform truth = yawTransform();
  double max_error = 0.0;
  std::size_t path_length = 0;
  // 20 Hz odometry, stamps between ground-truth samples (interpolated).
  for (int frame = 0; frame < 100; ++frame) {
    const double stamp = 1001.0023 + 0.05 * frame;
    const Pose estimate = truth.apply(toPose(trajectory.lookup(stamp, 0.01).sample));
    const TrackerUpdate update = tracker.processEstimate(stamp, estimate);
    if (frame < 4) {
      EXPECT_EQ(update.status, TrackerStatus::kCollectingAlignment) << frame;
      EXPECT_TRUE(update.new_path_samples.empty());
      continue;
    }
    ASSERT_EQ(update.status, TrackerStatus::kPublished) << frame;
    // The alignment poses are published along with the one that completes it.
    EXPECT_EQ(update.new_path_samples.size(), frame == 4 ? 5u : 1u);
    path_length += update.new_path_samples.size();
    EXPECT_DOUBLE_EQ(update.odometry.time, stamp);
    max_error = std::max({max_error, (update.odometry.position - estimate.position).norm(),
                          update.odometry.orientation.angularDistance(estimate.orientation)});
  }
  std::printf("  figure: aligned ground truth vs estimate max error = %.2e (threshold 1e-9)\n",
              max_error);
  EXPECT_LT(max_error, 1e-9);
  EXPECT_EQ(path_length, 100u);
  EXPECT_TRUE(tracker.isAligned());
}

TEST(AlignedGroundTruthTracker, YawModeKeepsRollPitchErrorsVisibleUnlike6Dof) {
  const GroundTruthTrajectory trajectory = circleTrajectory();
  RigidTransform tilted = yawTransform();
  const double tilt = 0.05;  // rad: an estimator whose gravity direction is off by ~3 deg
  tilted.rotation = tilted.rotation * Eigen::Quaterniond(Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitY()));
  for (AlignmentMode mode : {AlignmentMode::kYawAndTranslation, AlignmentMode::kFull6Dof}) {
    AlignedGroundTruthTracker tracker(trajectory, optionsWith(1, mode));
    double max_angle = 0.0;
    for (int frame = 0; frame < 50; ++frame) {
      const double stamp = 1000.5 + 0.1 * frame;
      const Pose estimate = tilted.apply(toPose(trajectory.lookup(stamp, 0.01).sample));
      const TrackerUpdate update = tracker.processEstimate(stamp, estimate);
      ASSERT_EQ(update.status, TrackerStatus::kPublished);
      max_angle = std::max(max_angle, update.odometry.orientation.angularDistance(estimate.orientation));
    }
    const bool yaw_mode = mode == AlignmentMode::kYawAndTranslation;
    std::printf("  figure: %s alignment, max orientation difference = %.2e rad (threshold %s)\n",
                yaw_mode ? "yaw" : "6-DOF", max_angle, yaw_mode ? "> 0.04" : "< 1e-9");
    if (yaw_mode) {
      EXPECT_GT(max_angle, 0.04);
    } else {
      EXPECT_LT(max_angle, 1e-9);
    }
  }
}

TEST(AlignedGroundTruthTracker, IgnoresBadEstimatesAndStampsOutsideTheGroundTruth) {
  const GroundTruthTrajectory trajectory = circleTrajectory();
  AlignedGroundTruthTracker tracker(trajectory, optionsWith(1, AlignmentMode::kYawAndTranslation));
  Pose nan_pose;
  nan_pose.position.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(tracker.processEstimate(1001.0, nan_pose).status, TrackerStatus::kInvalidEstimate);
  Pose unnormalized;
  unnormalized.orientation = Eigen::Quaterniond(2, 0, 0, 0);
  EXPECT_EQ(tracker.processEstimate(1001.0, unnormalized).status, TrackerStatus::kInvalidEstimate);
  EXPECT_EQ(tracker.processEstimate(std::numeric_limits<double>::infinity(), Pose()).status,
            TrackerStatus::kInvalidEstimate);
  const TrackerUpdate late = tracker.processEstimate(2000.0, Pose());
  EXPECT_EQ(late.status, TrackerStatus::kNoGroundTruth);
  EXPECT_NE(late.message.find("after the end"), std::string::npos) << late.message;
  EXPECT_FALSE(tracker.isAligned());
}

TEST(AlignedGroundTruthTracker, RestartsWhenTimeGoesBackwards) {
  const GroundTruthTrajectory trajectory = circleTrajectory();
  AlignedGroundTruthTracker tracker(trajectory, optionsWith(2, AlignmentMode::kYawAndTranslation));
  const RigidTransform truth = yawTransform();
  auto estimateAt = [&](double stamp) { return truth.apply(toPose(trajectory.lookup(stamp, 0.01).sample)); };
  EXPECT_EQ(tracker.processEstimate(1005.0, estimateAt(1005.0)).status, TrackerStatus::kCollectingAlignment);
  EXPECT_EQ(tracker.processEstimate(1005.1, estimateAt(1005.1)).status, TrackerStatus::kPublished);
  const TrackerUpdate replay = tracker.processEstimate(1001.0, estimateAt(1001.0));
  EXPECT_TRUE(replay.path_reset);
  EXPECT_EQ(replay.status, TrackerStatus::kCollectingAlignment);
  EXPECT_FALSE(tracker.isAligned());
}

// Real ground truth through the loader: a rigidly moved copy is reproduced within 1e-6 m.
TEST(AlignedGroundTruthTracker, RealGroundTruthFollowsATransformedCopy) {
  const std::string path = test::groundTruthDir() + "/V1_02_medium.csv";
  if (!test::fileExists(path)) GTEST_SKIP() << "real ground truth not found: " << path;
  GroundTruthFile file = loadGroundTruthFile(path);
  const GroundTruthTrajectory trajectory(file.samples, file.has_velocity);
  AlignedGroundTruthTracker tracker(trajectory, optionsWith(10, AlignmentMode::kYawAndTranslation));
  const RigidTransform truth = yawTransform();
  double max_error = 0.0;
  int published = 0;
  for (std::size_t i = 0; i < file.samples.size(); i += 10) {  // 20 Hz odometry
    const GroundTruthSample& sample = file.samples[i];
    const Pose estimate = truth.apply(toPose(sample));
    const TrackerUpdate update = tracker.processEstimate(sample.time, estimate);
    if (update.status != TrackerStatus::kPublished) continue;
    ++published;
    max_error = std::max(max_error, (update.odometry.position - estimate.position).norm());
  }
  std::printf("  figure: V1_02_medium transformed copy: %d poses published, max error = %.2e m "
              "(threshold 1e-6)\n", published, max_error);
  EXPECT_GT(published, 1600);
  EXPECT_LT(max_error, 1e-6);
}

}  // namespace
}  // namespace benchmark_publisher
