// Debug image of the tracked features (the node's /feature_tracker/feature_img).
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "feature_tracker/frame_result.h"

namespace feature_tracker {

// Track length at which the colour saturates (blue = new, red = tracked this long or longer).
constexpr int kLongTrackLength = 20;

// BGR copy of `grey` (CV_8UC1) with each feature drawn as a dot coloured by its track length and
// a line from its position at the previous published frame.
cv::Mat drawTracks(const cv::Mat& grey, const std::vector<Feature>& features);

}  // namespace feature_tracker
