// Rigid transform taking the ground truth's world frame into the estimator's world frame,
// estimated from matched (ground truth, estimate) body poses.
#pragma once

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "benchmark_publisher/ground_truth_sample.h"

namespace benchmark_publisher {

enum class AlignmentMode {
  // Rotation about gravity only: the estimator's world is gravity aligned, so its roll/pitch
  // must be compared, not aligned away.
  kYawAndTranslation,
  kFull6Dof,
};

struct RigidTransform {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Pose apply(const Pose& pose) const;
  GroundTruthSample apply(const GroundTruthSample& sample) const;
};

struct PosePair {
  Pose ground_truth;
  Pose estimate;
};

// Least-squares alignment  estimate_i ~ T * ground_truth_i  over orientations and positions:
// the rotation maximises sum_i trace(R^T R_est_i R_gt_i^T) (so a single pair already fixes it,
// even without motion), restricted to rotations about z in kYawAndTranslation mode; the
// translation then matches the mean positions. Throws std::invalid_argument for an empty input
// or when the yaw is undetermined (relative rotations with no component about z).
RigidTransform estimateAlignment(const std::vector<PosePair>& pairs, AlignmentMode mode);

}  // namespace benchmark_publisher
