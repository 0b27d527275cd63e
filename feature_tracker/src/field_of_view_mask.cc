#include "feature_tracker/field_of_view_mask.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace feature_tracker {

cv::Mat makeFieldOfViewMask(const camera_model::Camera& camera,
                            const FieldOfViewMaskOptions& options) {
  const int width = camera.imageWidth();
  const int height = camera.imageHeight();
  const double min_cos_angle = std::cos(options.max_angle_deg * M_PI / 180.0);
  const double max_round_trip_sq = options.max_round_trip_px * options.max_round_trip_px;
  cv::Mat mask(height, width, CV_8UC1, cv::Scalar(0));
  Eigen::Vector3d ray;
  Eigen::Vector2d reprojected;
  for (int y = 0; y < height; ++y) {
    uchar* row = mask.ptr<uchar>(y);
    for (int x = 0; x < width; ++x) {
      const Eigen::Vector2d pixel(x, y);
      camera.liftSphere(pixel, ray);
      if (!ray.allFinite() || ray.norm() == 0.0) continue;
      if (ray.z() / ray.norm() < min_cos_angle) continue;
      camera.spaceToPlane(ray, reprojected);
      if (!reprojected.allFinite() || (reprojected - pixel).squaredNorm() > max_round_trip_sq) {
        continue;
      }
      row[x] = 255;
    }
  }
  if (options.border_px > 0) {
    // Erosion with a zero border: the image edge counts as masked.
    const int side = 2 * options.border_px + 1;
    cv::erode(mask, mask, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(side, side)),
              cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  }
  return mask;
}

}  // namespace feature_tracker
