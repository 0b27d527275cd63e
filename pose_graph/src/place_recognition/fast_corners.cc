#include "pose_graph/place_recognition/fast_corners.h"

#include <opencv2/features2d.hpp>

#include <algorithm>
#include <stdexcept>

namespace pose_graph {

std::vector<cv::Point2f> detectStrongestFastCorners(const cv::Mat& grey, int threshold,
                                                    int max_corners) {
  if (grey.empty() || grey.type() != CV_8UC1) {
    throw std::invalid_argument("detectStrongestFastCorners needs a non-empty CV_8UC1 image");
  }
  std::vector<cv::KeyPoint> keypoints;
  cv::FAST(grey, keypoints, threshold, /*nonmaxSuppression=*/true);
  // Stable order (response, then position) so that the result does not depend on OpenCV's order.
  std::stable_sort(keypoints.begin(), keypoints.end(), [](const cv::KeyPoint& a, const cv::KeyPoint& b) {
    if (a.response != b.response) return a.response > b.response;
    if (a.pt.y != b.pt.y) return a.pt.y < b.pt.y;
    return a.pt.x < b.pt.x;
  });
  if (max_corners > 0 && static_cast<int>(keypoints.size()) > max_corners) {
    keypoints.resize(max_corners);
  }
  std::vector<cv::Point2f> corners;
  corners.reserve(keypoints.size());
  for (const cv::KeyPoint& k : keypoints) corners.push_back(k.pt);
  return corners;
}

}  // namespace pose_graph
