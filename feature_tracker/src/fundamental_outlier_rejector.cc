#include "feature_tracker/fundamental_outlier_rejector.h"

#include <opencv2/calib3d.hpp>

#include <algorithm>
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
  return static_cast<int>(std::count(inliers.begin(), inliers.end(), 1));
}

}  // namespace feature_tracker
