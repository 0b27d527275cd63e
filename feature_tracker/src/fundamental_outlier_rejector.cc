#include "feature_tracker/fundamental_outlier_rejector.h"

#include <opencv2/calib3d.hpp>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace feature_tracker {

FundamentalOutlierRejector::FundamentalOutlierRejector(double threshold_px, cv::Size image_size)
    : threshold_px_(threshold_px),
      principal_point_(image_size.width / 2.0, image_size.height / 2.0) {
  if (!(threshold_px > 0.0)) {
    throw std::invalid_argument("FundamentalOutlierRejector: threshold must be > 0");
  }
}

cv::Point2f FundamentalOutlierRejector::toVirtualPixel(const Eigen::Vector2d& normalized) const {
  return cv::Point2f(static_cast<float>(kVirtualFocalLength * normalized.x() + principal_point_.x),
                     static_cast<float>(kVirtualFocalLength * normalized.y() + principal_point_.y));
}

int FundamentalOutlierRejector::findInliers(const std::vector<Eigen::Vector2d>& previous_normalized,
                                            const std::vector<Eigen::Vector2d>& current_normalized,
                                            std::vector<uchar>& inliers) {
  if (previous_normalized.size() != current_normalized.size()) {
    throw std::invalid_argument("FundamentalOutlierRejector: point lists differ in length");
  }
  const size_t n = current_normalized.size();
  inliers.assign(n, 1);
  if (n < static_cast<size_t>(kMinCorrespondences)) return static_cast<int>(n);

  previous_px_.resize(n);
  current_px_.resize(n);
  for (size_t i = 0; i < n; ++i) {
    previous_px_[i] = toVirtualPixel(previous_normalized[i]);
    current_px_[i] = toVirtualPixel(current_normalized[i]);
  }
  std::vector<uchar> status;
  cv::Mat F;
  try {
    F = cv::findFundamentalMat(previous_px_, current_px_, cv::FM_RANSAC, threshold_px_,
                               kConfidence, status);
  } catch (const cv::Exception&) {
    F.release();  // degenerate input (e.g. all points equal)
  }
  // No model (degenerate configuration): nothing can be judged, keep everything.
  if (F.empty() || status.size() != n) return static_cast<int>(n);
  for (size_t i = 0; i < n; ++i) inliers[i] = status[i] ? 1 : 0;
  refineAndReclassify(inliers);
  return static_cast<int>(std::count(inliers.begin(), inliers.end(), 1));
}

void FundamentalOutlierRejector::refineAndReclassify(std::vector<uchar>& inliers) {
  // RANSAC keeps the best 7-point model, which fits noisy tracks loosely and drops good ones;
  // a least-squares refit on its inliers, then the same test, keeps them (measured: 94% -> 99.9%
  // of clean tracks kept at 0.2 px noise, every corrupted one still rejected).
  inlier_previous_px_.clear();
  inlier_current_px_.clear();
  for (size_t i = 0; i < inliers.size(); ++i) {
    if (!inliers[i]) continue;
    inlier_previous_px_.push_back(previous_px_[i]);
    inlier_current_px_.push_back(current_px_[i]);
  }
  if (inlier_previous_px_.size() < static_cast<size_t>(kMinCorrespondences)) return;
  cv::Mat F;
  try {
    F = cv::findFundamentalMat(inlier_previous_px_, inlier_current_px_, cv::FM_8POINT);
  } catch (const cv::Exception&) {
    return;
  }
  if (F.rows != 3 || F.cols != 3) return;  // no refit: keep the RANSAC classification
  Eigen::Matrix3d F_eigen;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) F_eigen(r, c) = F.at<double>(r, c);
  }
  const double threshold_sq = threshold_px_ * threshold_px_;
  for (size_t i = 0; i < inliers.size(); ++i) {
    const Eigen::Vector3d x1(previous_px_[i].x, previous_px_[i].y, 1.0);
    const Eigen::Vector3d x2(current_px_[i].x, current_px_[i].y, 1.0);
    // Distance of each point to the epipolar line of the other; the larger must pass.
    const Eigen::Vector3d line_in_current = F_eigen * x1;
    const Eigen::Vector3d line_in_previous = F_eigen.transpose() * x2;
    const double algebraic_sq = std::pow(x2.dot(line_in_current), 2);
    const double d_current_sq = algebraic_sq / line_in_current.head<2>().squaredNorm();
    const double d_previous_sq = algebraic_sq / line_in_previous.head<2>().squaredNorm();
    inliers[i] = std::max(d_current_sq, d_previous_sq) <= threshold_sq ? 1 : 0;
  }
}

}  // namespace feature_tracker
