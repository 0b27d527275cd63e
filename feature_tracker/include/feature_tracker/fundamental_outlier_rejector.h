// Rejects correspondences that disagree with a single epipolar geometry (fundamental-matrix
// RANSAC, then one least-squares refit on its inliers and the same threshold test). Points come undistorted on the normalized plane and are reprojected through a virtual
// pinhole (focal 460 px, principal point at the image centre), so the pixel threshold means the
// same for any lens model.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

namespace feature_tracker {

class FundamentalOutlierRejector {
 public:
  static constexpr double kVirtualFocalLength = 460.0;
  static constexpr double kConfidence = 0.99;
  // A fundamental matrix needs 8 correspondences; below that nothing is rejected.
  static constexpr int kMinCorrespondences = 8;

  // threshold_px > 0: largest distance (virtual px) to the epipolar line of an inlier.
  FundamentalOutlierRejector(double threshold_px, cv::Size image_size);

  // inliers[i] = 1 if pair i is consistent, 0 if rejected. Returns the number of inliers.
  // Throws std::invalid_argument if the two lists differ in length.
  int findInliers(const std::vector<Eigen::Vector2d>& previous_normalized,
                  const std::vector<Eigen::Vector2d>& current_normalized,
                  std::vector<uchar>& inliers);


 private:
  cv::Point2f toVirtualPixel(const Eigen::Vector2d& normalized) const;
  // Refits F to the RANSAC inliers (least squares) and re-tests every pair against it.
  void refineAndReclassify(std::vector<uchar>& inliers);

  double threshold_px_;
  cv::Point2d principal_point_;
  std::vector<cv::Point2f> previous_px_, current_px_;
  std::vector<cv::Point2f> inlier_previous_px_, inlier_current_px_;
};

}  // namespace feature_tracker
