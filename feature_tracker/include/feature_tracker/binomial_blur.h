// 3x3 binomial blur ([1 2 1]^T [1 2 1] / 16) of 8-bit grey images with BORDER_REFLECT_101, the
// result of cv::GaussianBlur(src, dst, cv::Size(3, 3), 0, 0, cv::BORDER_REFLECT_101) to the
// bit (integer sums, rounded half up, as OpenCV's fixed-point path; checked by the test) at
// about a third of its cost: on 752x480 images OpenCV spent ~0.2 ms per image in its generic
// fixed-point filter, a tenth of the tracker's time per image.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace feature_tracker {

class BinomialBlur {
 public:
  // src: non-empty CV_8UC1, blurred as an image of its own (a region of interest as with
  // BORDER_ISOLATED); dst must not share src's data. Throws std::invalid_argument
  // otherwise.
  void apply(const cv::Mat& src, cv::Mat& dst);

 private:
  std::vector<uint16_t> column_sums_;  // one row: src(y-1) + 2 src(y) + src(y+1)
};

}  // namespace feature_tracker
