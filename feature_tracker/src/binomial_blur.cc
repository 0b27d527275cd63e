#include "feature_tracker/binomial_blur.h"

#include <opencv2/imgproc.hpp>

#include <stdexcept>

namespace feature_tracker {

void BinomialBlur::apply(const cv::Mat& src, cv::Mat& dst) {
  if (src.empty() || src.type() != CV_8UC1) {
    throw std::invalid_argument("BinomialBlur: src must be a non-empty CV_8UC1 image");
  }
  if (!dst.empty() && dst.data == src.data) {
    throw std::invalid_argument("BinomialBlur: dst must not share src's data");
  }
  const int rows = src.rows, cols = src.cols;
  if (rows < 2 || cols < 2) {  // reflection needs two pixels per axis
    cv::GaussianBlur(src, dst, cv::Size(3, 3), 0, 0, cv::BORDER_REFLECT_101);
    return;
  }
  dst.create(src.size(), CV_8UC1);
  column_sums_.resize(static_cast<size_t>(cols));
  uint16_t* v = column_sums_.data();
  for (int y = 0; y < rows; ++y) {
    // BORDER_REFLECT_101: row -1 is row 1, row `rows` is row rows - 2.
    const uchar* up = src.ptr<uchar>(y > 0 ? y - 1 : 1);
    const uchar* mid = src.ptr<uchar>(y);
    const uchar* down = src.ptr<uchar>(y + 1 < rows ? y + 1 : rows - 2);
    // Plain loops over 16-bit sums (at most 16 x 255): vectorized by the compiler.
    for (int x = 0; x < cols; ++x) {
      v[x] = static_cast<uint16_t>(up[x] + 2 * mid[x] + down[x]);
    }
    uchar* out = dst.ptr<uchar>(y);
    out[0] = static_cast<uchar>((2 * v[1] + 2 * v[0] + 8) >> 4);
    for (int x = 1; x + 1 < cols; ++x) {
      out[x] = static_cast<uchar>((v[x - 1] + 2 * v[x] + v[x + 1] + 8) >> 4);
    }
    out[cols - 1] = static_cast<uchar>((2 * v[cols - 2] + 2 * v[cols - 1] + 8) >> 4);
  }
}

}  // namespace feature_tracker
