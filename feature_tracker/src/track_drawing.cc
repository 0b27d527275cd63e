#include "feature_tracker/track_drawing.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>

namespace feature_tracker {

cv::Mat drawTracks(const cv::Mat& grey, const std::vector<Feature>& features) {
  cv::Mat canvas;
  cv::cvtColor(grey, canvas, cv::COLOR_GRAY2BGR);
  for (const Feature& f : features) {
    const double age = std::min(1.0, static_cast<double>(f.track_length) / kLongTrackLength);
    const cv::Scalar colour(255.0 * (1.0 - age), 64.0, 255.0 * age);
    cv::line(canvas, f.previous_pixel, f.pixel, colour, 1, cv::LINE_AA);
    cv::circle(canvas, f.pixel, 2, colour, 2, cv::LINE_AA);
  }
  return canvas;
}

}  // namespace feature_tracker
