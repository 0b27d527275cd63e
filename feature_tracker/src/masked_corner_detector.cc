#include "feature_tracker/masked_corner_detector.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <stdexcept>

namespace feature_tracker {
namespace {

// cornerMinEigenVal's 3x3 box filter mirrors at the edge of the area it is given; responses
// within this many pixels of a cut that is not the image border are recomputed from a larger area.
constexpr int kResponsePad = 3;
constexpr int kBlockSize = 3;
constexpr int kSobelSize = 3;

cv::Rect grow(const cv::Rect& r, int by, const cv::Rect& bounds) {
  return cv::Rect(r.x - by, r.y - by, r.width + 2 * by, r.height + 2 * by) & bounds;
}

}  // namespace

MaskedCornerDetector::MaskedCornerDetector(const Options& options) : options_(options) {
  if (!(options.quality_level > 0.0 && options.quality_level < 1.0)) {
    throw std::invalid_argument("MaskedCornerDetector: quality_level must be in (0, 1)");
  }
  if (!(options.min_distance >= 0.0)) {
    throw std::invalid_argument("MaskedCornerDetector: min_distance must be >= 0");
  }
  if (options.tile_size < 8) {
    throw std::invalid_argument("MaskedCornerDetector: tile_size must be >= 8");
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
  if (max_corners <= 0) return;

  computeResponseInOpenTiles(image, mask);
  if (open_tiles_.empty()) return;
  const float threshold = static_cast<float>(largestOpenResponse(mask) * options_.quality_level);
  collectLocalMaxima(mask, threshold);
  selectSpreadCorners(max_corners, corners);
}

void MaskedCornerDetector::computeResponseInOpenTiles(const cv::Mat& image, const cv::Mat& mask) {
  const int tile = options_.tile_size;
  const int tiles_x = (image.cols + tile - 1) / tile;
  const cv::Rect bounds(0, 0, image.cols, image.rows);
  response_.create(image.size(), CV_32F);
  open_tiles_.clear();
  for (int y0 = 0; y0 < image.rows; y0 += tile) {
    // Consecutive open tiles of a row are handled as one strip: fewer, larger filter calls.
    int run_start = -1;
    for (int tx = 0; tx <= tiles_x; ++tx) {  // tx == tiles_x closes the last strip
      const int x0 = tx * tile;
      bool open = false;
      if (tx < tiles_x) {
        const cv::Rect r = cv::Rect(x0, y0, tile, tile) & bounds;
        open = mask.empty() || cv::countNonZero(mask(r)) > 0;
        if (open) open_tiles_.push_back(r);
      }
      if (open && run_start < 0) run_start = x0;
      if (!open && run_start >= 0) {
        const cv::Rect run = cv::Rect(run_start, y0, x0 - run_start, tile) & bounds;
        const cv::Rect needed = grow(run, 1, bounds);  // the local-maximum test reads 1 px around
        const cv::Rect computed = grow(run, kResponsePad, bounds);
        cv::cornerMinEigenVal(image(computed), tile_response_, kBlockSize, kSobelSize);
        tile_response_(needed - computed.tl()).copyTo(response_(needed));
        run_start = -1;
      }
    }
  }
}

float MaskedCornerDetector::largestOpenResponse(const cv::Mat& mask) const {
  float largest = 0.0f;
  for (const cv::Rect& r : open_tiles_) {
    for (int y = r.y; y < r.y + r.height; ++y) {
      const float* row = response_.ptr<float>(y);
      const uchar* mask_row = mask.empty() ? nullptr : mask.ptr<uchar>(y);
      for (int x = r.x; x < r.x + r.width; ++x) {
        if ((!mask_row || mask_row[x]) && row[x] > largest) largest = row[x];
      }
    }
  }
  return largest;
}

void MaskedCornerDetector::collectLocalMaxima(const cv::Mat& mask, float threshold) {
  candidates_.clear();
  const int last_x = response_.cols - 1;
  const int last_y = response_.rows - 1;
  for (const cv::Rect& r : open_tiles_) {
    // The outermost image pixels are never corners (as in goodFeaturesToTrack).
    const int y_begin = std::max(r.y, 1), y_end = std::min(r.y + r.height, last_y);
    const int x_begin = std::max(r.x, 1), x_end = std::min(r.x + r.width, last_x);
    for (int y = y_begin; y < y_end; ++y) {
      const float* above = response_.ptr<float>(y - 1);
      const float* row = response_.ptr<float>(y);
      const float* below = response_.ptr<float>(y + 1);
      const uchar* mask_row = mask.empty() ? nullptr : mask.ptr<uchar>(y);
      for (int x = x_begin; x < x_end; ++x) {
        const float v = row[x];
        if (!(v > threshold) || (mask_row && !mask_row[x])) continue;
        if (v < row[x - 1] || v < row[x + 1] || v < above[x - 1] || v < above[x] ||
            v < above[x + 1] || v < below[x - 1] || v < below[x] || v < below[x + 1]) {
          continue;
        }
        candidates_.push_back({v, y, x});
      }
    }
  }
}

void MaskedCornerDetector::selectSpreadCorners(int max_corners,
                                               std::vector<cv::Point2f>& corners) {
  // Strongest first; equal responses in the same order as goodFeaturesToTrack (later pixel first).
  std::sort(candidates_.begin(), candidates_.end(), [](const Candidate& a, const Candidate& b) {
    if (a.response != b.response) return a.response > b.response;
    if (a.y != b.y) return a.y > b.y;
    return a.x > b.x;
  });
  const double min_distance = options_.min_distance;
  if (min_distance < 1.0) {  // distinct pixels are always >= 1 px apart
    for (const Candidate& c : candidates_) {
      if (static_cast<int>(corners.size()) >= max_corners) break;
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
  for (const Candidate& c : candidates_) {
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
