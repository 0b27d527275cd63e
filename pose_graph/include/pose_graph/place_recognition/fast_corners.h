// The extra corners of a keyframe for place recognition (and the vocabulary's training points).
#pragma once

#include <opencv2/core.hpp>

#include <vector>

namespace pose_graph {

// FAST-9 corners with non-maximum suppression, the `max_corners` strongest (all when <= 0),
// strongest first. `grey` is CV_8UC1.
std::vector<cv::Point2f> detectStrongestFastCorners(const cv::Mat& grey, int threshold,
                                                    int max_corners);

}  // namespace pose_graph
