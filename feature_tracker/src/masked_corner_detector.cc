#include "feature_tracker/masked_corner_detector.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "avx2_clones.h"

namespace feature_tracker {
namespace {

// Index of the BORDER_REFLECT_101 neighbour (what the Sobel and box filters of
// cornerMinEigenVal use at the image edge) for i in [-1, n].
inline int reflect101(int i, int n) { return i < 0 ? 1 : (i >= n ? n - 2 : i); }

// First x in [x, end) with row[x] != 0 (end if none); skips zero bytes eight at a time, since
// masks are mostly zero.
inline int nextNonZero(const uchar* row, int x, int end) {
  while (x + 8 <= end) {
    uint64_t word;
    std::memcpy(&word, row + x, sizeof(word));
    if (word != 0) break;
    x += 8;
  }
  while (x < end && !row[x]) ++x;
  return x;
}

// First x in [x, end) with row[x] == 0 (end if none), eight bytes at a time while none is zero.
inline int nextZero(const uchar* row, int x, int end) {
  constexpr uint64_t kOnes = 0x0101010101010101ull, kHighs = 0x8080808080808080ull;
  while (x + 8 <= end) {
    uint64_t word;
    std::memcpy(&word, row + x, sizeof(word));
    if (((word - kOnes) & ~word & kHighs) != 0) break;  // some byte is zero
    x += 8;
  }
  while (x < end && row[x]) ++x;
  return x;
}

// Smaller eigenvalue of [a b; b c], in float like cornerMinEigenVal (a, b, c < 2^24 are exact
// in a float).
inline float minEigenvalue(int32_t a, int32_t b, int32_t c) {
  const float d = static_cast<float>(a - c);
  const float fb = static_cast<float>(b);
  return 0.5f * (static_cast<float>(a + c) - __builtin_sqrtf(d * d + 4.0f * fb * fb));
}

// The per-pixel loops (AVX2 clones: avx2_clones.h). Column sums of the gradients' products over
// three rows, for x in [begin, end) (exact in 32 bits: |gradient| <= 1020, so a 3x3 sum of
// products is below 1e7).
FEATURE_TRACKER_AVX2_CLONES
void sumGradientColumns(const short* const gx[3], const short* const gy[3], int begin, int end,
                        int32_t* __restrict xx, int32_t* __restrict xy, int32_t* __restrict yy) {
  for (int x = begin; x < end; ++x) {
    const int32_t a0 = gx[0][x], a1 = gx[1][x], a2 = gx[2][x];
    const int32_t b0 = gy[0][x], b1 = gy[1][x], b2 = gy[2][x];
    xx[x] = a0 * a0 + a1 * a1 + a2 * a2;
    xy[x] = a0 * b0 + a1 * b1 + a2 * b2;
    yy[x] = b0 * b0 + b1 * b1 + b2 * b2;
  }
}

// The response at x in [begin, end) from the column sums at x - 1, x, x + 1.
FEATURE_TRACKER_AVX2_CLONES
void minEigenvalueRow(const int32_t* __restrict xx, const int32_t* __restrict xy,
                      const int32_t* __restrict yy, int begin, int end, float* __restrict out) {
  for (int x = begin; x < end; ++x) {
    out[x] = minEigenvalue(xx[x - 1] + xx[x] + xx[x + 1], xy[x - 1] + xy[x] + xy[x + 1],
                           yy[x - 1] + yy[x] + yy[x + 1]);
  }
}

// max(largest, the responses at open pixels of [begin, end)): a select-and-max, so that it
// vectorizes (responses are finite).
FEATURE_TRACKER_AVX2_CLONES
float openMaximum(const float* __restrict response, const uchar* __restrict mask_row, int begin,
                  int end, float largest) {
  for (int x = begin; x < end; ++x) {
    const float v = (!mask_row || mask_row[x]) ? response[x] : 0.0f;
    largest = v > largest ? v : largest;
  }
  return largest;
}

// Local-maximum flags over [begin, end) in one branch-free pass; in textured areas the outcome
// per pixel is a coin flip, which branches pay for dearly.
FEATURE_TRACKER_AVX2_CLONES
void flagLocalMaxima(const float* __restrict above, const float* __restrict row,
                     const float* __restrict below, int begin, int end, float threshold,
                     uchar* __restrict flags) {
  for (int i = begin; i < end; ++i) {
    const float v = row[i];
    flags[i] = (v > threshold) & (v >= row[i - 1]) & (v >= row[i + 1]) & (v >= above[i - 1]) &
               (v >= above[i]) & (v >= above[i + 1]) & (v >= below[i - 1]) & (v >= below[i]) &
               (v >= below[i + 1]);
  }
}

}  // namespace

MaskedCornerDetector::MaskedCornerDetector(const Options& options) : options_(options) {
  if (!(options.quality_level > 0.0 && options.quality_level < 1.0)) {
    throw std::invalid_argument("MaskedCornerDetector: quality_level must be in (0, 1)");
  }
  if (!(options.min_distance >= 0.0)) {
    throw std::invalid_argument("MaskedCornerDetector: min_distance must be >= 0");
  }
}

void MaskedCornerDetector::detect(const cv::Mat& image, const cv::Mat& mask, int max_corners,
                                  std::vector<cv::Point2f>& corners) {
  corners.clear();
  if (image.empty() || image.type() != CV_8UC1) {
    throw std::invalid_argument("MaskedCornerDetector: image must be a non-empty CV_8UC1 image");
  }
  if (!mask.empty() && (mask.type() != CV_8UC1 || mask.size() != image.size())) {
    throw std::invalid_argument("MaskedCornerDetector: mask must be CV_8UC1 of the image size");
  }
  // Corners need a pixel on each side.
  if (max_corners <= 0 || image.rows < 3 || image.cols < 3) return;

  cv::spatialGradient(image, grad_x_, grad_y_, 3, cv::BORDER_REFLECT_101);
  const float largest = computeResponse(mask);
  const float threshold = static_cast<float>(largest * options_.quality_level);
  collectLocalMaxima(mask, threshold);
  selectSpreadCorners(max_corners, corners);
}

float MaskedCornerDetector::computeResponse(const cv::Mat& mask) {
  const int rows = grad_x_.rows, cols = grad_x_.cols;
  response_.create(rows, cols, CV_32F);
  column_xx_.resize(cols);
  column_xy_.resize(cols);
  column_yy_.resize(cols);
  float largest = 0.0f;
  if (mask.empty()) {
    for (int y = 0; y < rows; ++y) computeRowSpan(y, 0, cols, nullptr, largest);
    return largest;
  }
  cv::dilate(mask, needed_, cv::Mat());  // the local-maximum test reads the 8 neighbours
  for (int y = 0; y < rows; ++y) {
    const uchar* needed_row = needed_.ptr<uchar>(y);
    const uchar* mask_row = mask.ptr<uchar>(y);
    int x = 0;
    while (x < cols) {
      const int begin = nextNonZero(needed_row, x, cols);
      x = nextZero(needed_row, begin, cols);
      if (x > begin) computeRowSpan(y, begin, x, mask_row, largest);
    }
  }
  return largest;
}

void MaskedCornerDetector::computeRowSpan(int y, int begin, int end, const uchar* mask_row,
                                          float& largest) {
  const int rows = grad_x_.rows, cols = grad_x_.cols;
  const short* gx[3] = {grad_x_.ptr<short>(reflect101(y - 1, rows)), grad_x_.ptr<short>(y),
                        grad_x_.ptr<short>(reflect101(y + 1, rows))};
  const short* gy[3] = {grad_y_.ptr<short>(reflect101(y - 1, rows)), grad_y_.ptr<short>(y),
                        grad_y_.ptr<short>(reflect101(y + 1, rows))};
  // Column sums for the span and one column each side.
  const int c_begin = std::max(begin - 1, 0), c_end = std::min(end + 1, cols);
  const int32_t* xx = column_xx_.data();
  const int32_t* xy = column_xy_.data();
  const int32_t* yy = column_yy_.data();
  sumGradientColumns(gx, gy, c_begin, c_end, column_xx_.data(), column_xy_.data(),
                     column_yy_.data());
  // The image edge mirrors (x = -1 is x = 1): the edge pixels apart, so the main loop reads
  // x - 1 and x + 1 directly.
  float* out = response_.ptr<float>(y);
  auto at = [&](int x) {
    const int l = reflect101(x - 1, cols), r = reflect101(x + 1, cols);
    return minEigenvalue(xx[l] + xx[x] + xx[r], xy[l] + xy[x] + xy[r], yy[l] + yy[x] + yy[r]);
  };
  const int inner_begin = std::max(begin, 1), inner_end = std::min(end, cols - 1);
  if (begin == 0) out[0] = at(0);
  minEigenvalueRow(xx, xy, yy, inner_begin, inner_end, out);
  if (end == cols) out[cols - 1] = at(cols - 1);
  // Largest response at an open pixel: the quality threshold's reference.
  largest = openMaximum(out, mask_row, begin, end, largest);
}

void MaskedCornerDetector::collectLocalMaxima(const cv::Mat& mask, float threshold) {
  candidates_.clear();
  local_maximum_.resize(response_.cols);
  // The outermost image pixels are never corners (as in goodFeaturesToTrack).
  const int end = response_.cols - 1;
  for (int y = 1; y < response_.rows - 1; ++y) {
    const float* above = response_.ptr<float>(y - 1);
    const float* row = response_.ptr<float>(y);
    const float* below = response_.ptr<float>(y + 1);
    const uchar* mask_row = mask.empty() ? nullptr : mask.ptr<uchar>(y);
    int x = 1;
    while (x < end) {
      const int begin = mask_row ? nextNonZero(mask_row, x, end) : x;
      x = mask_row ? nextZero(mask_row, begin, end) : end;
      uchar* flags = local_maximum_.data();
      flagLocalMaxima(above, row, below, begin, x, threshold, flags);
      for (int i = begin; i < x; ++i) {
        if (flags[i]) candidates_.push_back({row[i], y, i});
      }
    }
  }
}

void MaskedCornerDetector::selectSpreadCorners(int max_corners,
                                               std::vector<cv::Point2f>& corners) {
  // Strongest first; equal responses in the same order as goodFeaturesToTrack (later pixel first).
  const auto stronger = [](const Candidate& a, const Candidate& b) {
    if (a.response != b.response) return a.response > b.response;
    if (a.y != b.y) return a.y > b.y;
    return a.x > b.x;
  };
  // Candidates are sorted in batches, as far as the selection gets: in weak textures there are
  // tens of thousands of them and only the first few hundred are ever looked at.
  size_t sorted_end = 0;
  auto candidateAt = [&](size_t k) -> const Candidate& {
    if (k >= sorted_end) {
      const size_t batch = std::max<size_t>(256, 8 * static_cast<size_t>(max_corners));
      sorted_end = std::min(candidates_.size(), k + batch);
      std::partial_sort(candidates_.begin() + k, candidates_.begin() + sorted_end,
                        candidates_.end(), stronger);
    }
    return candidates_[k];
  };
  const double min_distance = options_.min_distance;
  if (min_distance < 1.0) {  // distinct pixels are always >= 1 px apart
    for (size_t k = 0; k < candidates_.size(); ++k) {
      if (static_cast<int>(corners.size()) >= max_corners) break;
      const Candidate& c = candidateAt(k);
      corners.emplace_back(static_cast<float>(c.x), static_cast<float>(c.y));
    }
    return;
  }
  // Kept corners are binned in cells of min_distance: a conflict can only be in the 3x3 cells
  // around a candidate.
  const double min_distance_sq = min_distance * min_distance;
  const int cell = std::max(1, static_cast<int>(min_distance));
  const int grid_w = (response_.cols + cell - 1) / cell;
  const int grid_h = (response_.rows + cell - 1) / cell;
  cell_first_.assign(static_cast<size_t>(grid_w) * grid_h, -1);
  next_in_cell_.clear();
  for (size_t k = 0; k < candidates_.size(); ++k) {
    const Candidate& c = candidateAt(k);
    const int cx = c.x / cell, cy = c.y / cell;
    bool far_enough = true;
    for (int gy = std::max(cy - 1, 0); gy <= std::min(cy + 1, grid_h - 1) && far_enough; ++gy) {
      for (int gx = std::max(cx - 1, 0); gx <= std::min(cx + 1, grid_w - 1) && far_enough; ++gx) {
        for (int k = cell_first_[gy * grid_w + gx]; k >= 0; k = next_in_cell_[k]) {
          const double dx = c.x - corners[k].x, dy = c.y - corners[k].y;
          if (dx * dx + dy * dy < min_distance_sq) {
            far_enough = false;
            break;
          }
        }
      }
    }
    if (!far_enough) continue;
    const int index = static_cast<int>(corners.size());
    corners.emplace_back(static_cast<float>(c.x), static_cast<float>(c.y));
    next_in_cell_.push_back(cell_first_[cy * grid_w + cx]);
    cell_first_[cy * grid_w + cx] = index;
    if (index + 1 >= max_corners) break;
  }
}

}  // namespace feature_tracker
