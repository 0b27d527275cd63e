// Relative pose of two calibrated views from normalized point pairs: the five-point method
// (OpenCV findEssentialMat with USAC, i.e. RANSAC with local optimization) followed by
// recoverPose's cheirality test. Used by the
// vision-only SfM (reference frame vs newest frame) and by the extrinsic rotation calibration.
#pragma once

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

namespace vins_estimator {

struct RelativePoseOptions {
  // Max distance to the epipolar line, normalized units (1 px at the virtual focal length 460).
  double ransac_threshold = 1.0 / 460.0;
  double ransac_confidence = 0.999;
  int min_correspondences = 15;
  int min_inliers = 12;  // after RANSAC and the cheirality test
};

struct RelativePoseResult {
  bool success = false;
  std::string reason;  // why it failed
  // Second camera from first: X_second = R * X_first + t, |t| = 1 (scale unknown).
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  int inlier_count = 0;
  std::vector<bool> inliers;  // per input pair
};

// `pairs[i]` = (point in the first camera, point in the second camera), normalized (x, y, 1);
// non-finite pairs or pairs with z <= 0 are ignored (counted as outliers).
RelativePoseResult estimateRelativePose(
    const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& pairs,
    const RelativePoseOptions& options = RelativePoseOptions());

}  // namespace vins_estimator
