#include "vins_estimator/initial/relative_pose.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

namespace vins_estimator {

RelativePoseResult estimateRelativePose(
    const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& pairs,
    const RelativePoseOptions& options) {
  RelativePoseResult result;
  result.inliers.assign(pairs.size(), false);
  std::vector<cv::Point2d> first, second;
  std::vector<size_t> input_index;
  for (size_t i = 0; i < pairs.size(); ++i) {
    const Eigen::Vector3d& a = pairs[i].first;
    const Eigen::Vector3d& b = pairs[i].second;
    if (!a.allFinite() || !b.allFinite() || a.z() <= 0.0 || b.z() <= 0.0) continue;
    first.emplace_back(a.x() / a.z(), a.y() / a.z());
    second.emplace_back(b.x() / b.z(), b.y() / b.z());
    input_index.push_back(i);
  }
  if (static_cast<int>(first.size()) < options.min_correspondences) {
    result.reason = "only " + std::to_string(first.size()) + " usable correspondences (need " +
                    std::to_string(options.min_correspondences) + ")";
    return result;
  }

  cv::Mat mask;
  cv::Mat E;
  try {
    // USAC rather than plain RANSAC: its local optimization refines the model on the inliers,
    // which the SfM's bundle adjustment needs as a start (plain RANSAC returns the best
    // minimal-sample model and left the adjustment many iterations in a shallow valley).
    E = cv::findEssentialMat(first, second, 1.0, cv::Point2d(0.0, 0.0), cv::USAC_DEFAULT,
                             options.ransac_confidence, options.ransac_threshold, mask);
  } catch (const cv::Exception& e) {
    result.reason = std::string("findEssentialMat failed: ") + e.what();
    return result;
  }
  // Degenerate input can give no solution or several stacked 3x3 ones; only a unique one is used.
  if (E.rows != 3 || E.cols != 3) {
    result.reason = "no unique essential matrix (" + std::to_string(E.rows / 3) + " solutions)";
    return result;
  }
  cv::Mat R_cv, t_cv;
  const int inliers =
      cv::recoverPose(E, first, second, R_cv, t_cv, 1.0, cv::Point2d(0.0, 0.0), mask);
  if (inliers < options.min_inliers) {
    result.reason = "only " + std::to_string(inliers) + " inliers after RANSAC and cheirality (need " +
                    std::to_string(options.min_inliers) + ")";
    return result;
  }
  cv::cv2eigen(R_cv, result.R);
  cv::cv2eigen(t_cv, result.t);
  if (!result.R.allFinite() || !result.t.allFinite() || result.t.norm() < 1e-9) {
    result.reason = "recoverPose gave a non-finite or zero pose";
    return result;
  }
  result.t.normalize();
  for (int i = 0; i < mask.rows; ++i) result.inliers[input_index[i]] = mask.at<uchar>(i) != 0;
  result.inlier_count = inliers;
  result.success = true;
  return result;
}

}  // namespace vins_estimator
