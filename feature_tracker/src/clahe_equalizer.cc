#include "feature_tracker/clahe_equalizer.h"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "avx2_clones.h"

namespace feature_tracker {
namespace {

constexpr int kBins = 256;
// Adding and removing 2^23 rounds a float in [0, 2^23) to the nearest integer (ties to even,
// like cvRound) in a form compilers vectorize.
constexpr float kRoundingBias = 8388608.0f;

// The two blending loops: 8-wide arithmetic cut the blend by ~25% here (explicit gathers for the
// look-ups were no faster).
FEATURE_TRACKER_AVX2_CLONES
void blendRowTables(const float* __restrict top, const float* __restrict bottom, float top_weight,
                    float bottom_weight, size_t size, float* __restrict out) {
  for (size_t i = 0; i < size; ++i) out[i] = top[i] * top_weight + bottom[i] * bottom_weight;
}

FEATURE_TRACKER_AVX2_CLONES
void blendPixels(const float* __restrict left_table, const float* __restrict right_table,
                 const float* __restrict left_weight, const float* __restrict right_weight,
                 const uchar* __restrict in, int begin, int end, uchar* __restrict out) {
  for (int x = begin; x < end; ++x) {
    const int v = in[x];
    const float blended = left_table[v] * left_weight[x] + right_table[v] * right_weight[x];
    // A convex blend of values in [0, 255]: no saturation needed.
    out[x] = static_cast<uchar>(static_cast<int>((blended + kRoundingBias) - kRoundingBias));
  }
}

}  // namespace

ClaheEqualizer::ClaheEqualizer(double clip_limit, int tiles)
    : clip_limit_(clip_limit), tiles_(tiles) {
  if (!(clip_limit > 0.0) || !std::isfinite(clip_limit)) {
    throw std::invalid_argument("ClaheEqualizer: clip_limit must be finite and > 0");
  }
  if (tiles < 1) throw std::invalid_argument("ClaheEqualizer: tiles must be >= 1");
}

void ClaheEqualizer::apply(const cv::Mat& src, cv::Mat& dst) {
  if (src.type() != CV_8UC1 || src.cols < tiles_ || src.rows < tiles_) {
    throw std::invalid_argument("ClaheEqualizer: needs a CV_8UC1 image of at least tiles x tiles");
  }
  if (!dst.empty() && dst.datastart == src.datastart) {
    throw std::invalid_argument("ClaheEqualizer: dst shares src's data");
  }
  buildLookUpTables(src);
  blendTables(src, dst);
}

void ClaheEqualizer::buildLookUpTables(const cv::Mat& src) {
  // Sizes that are not a multiple of the tile count are extended by mirroring, so that all
  // tiles have one size (OpenCV's rule).
  const cv::Mat* image = &src;
  if (src.cols % tiles_ != 0 || src.rows % tiles_ != 0) {
    cv::copyMakeBorder(src, padded_, 0, (tiles_ - src.rows % tiles_) % tiles_, 0,
                       (tiles_ - src.cols % tiles_) % tiles_, cv::BORDER_REFLECT_101);
    image = &padded_;
  }
  tile_size_ = cv::Size(image->cols / tiles_, image->rows / tiles_);
  const int tile_area = tile_size_.area();
  const int clip = std::max(1, static_cast<int>(clip_limit_ * tile_area / kBins));
  const float scale = static_cast<float>(kBins - 1) / tile_area;
  tables_.resize(static_cast<size_t>(tiles_) * tiles_ * kBins);
  for (int ty = 0; ty < tiles_; ++ty) {
    for (int tx = 0; tx < tiles_; ++tx) {
      // Two interleaved histograms: runs of equal pixels do not wait on one counter.
      int hist[kBins] = {0}, hist_odd[kBins] = {0};
      for (int y = ty * tile_size_.height; y < (ty + 1) * tile_size_.height; ++y) {
        const uchar* row = image->ptr<uchar>(y) + tx * tile_size_.width;
        int x = 0;
        for (; x + 1 < tile_size_.width; x += 2) {
          ++hist[row[x]];
          ++hist_odd[row[x + 1]];
        }
        if (x < tile_size_.width) ++hist[row[x]];
      }
      int excess = 0;
      for (int i = 0; i < kBins; ++i) {
        hist[i] += hist_odd[i];
        if (hist[i] > clip) {
          excess += hist[i] - clip;
          hist[i] = clip;
        }
      }
      // The clipped counts go back evenly; the remainder to every (256 / remainder)-th bin.
      const int per_bin = excess / kBins;
      int remainder = excess - per_bin * kBins;
      for (int i = 0; i < kBins; ++i) hist[i] += per_bin;
      if (remainder > 0) {
        const int step = std::max(kBins / remainder, 1);
        for (int i = 0; i < kBins && remainder > 0; i += step, --remainder) ++hist[i];
      }
      // Stored as float (exact: whole grey levels) for the blending, which runs on floats.
      float* table = &tables_[(static_cast<size_t>(ty) * tiles_ + tx) * kBins];
      int cumulative = 0;
      for (int i = 0; i < kBins; ++i) {
        cumulative += hist[i];
        table[i] = cv::saturate_cast<uchar>(cumulative * scale);
      }
    }
  }
}

void ClaheEqualizer::blendTables(const cv::Mat& src, cv::Mat& dst) {
  dst.create(src.size(), CV_8UC1);
  const int cols = src.cols;
  const float inv_tile_w = 1.0f / tile_size_.width;
  const float inv_tile_h = 1.0f / tile_size_.height;
  left_weight_.resize(cols);
  right_weight_.resize(cols);
  // Column spans between tile centres share their two tables: span s (from -1) blends tiles
  // max(s, 0) and min(s + 1, tiles - 1); beyond the outer centres the edge tile is used alone.
  spans_.clear();
  for (int x = 0; x < cols; ++x) {
    const float txf = x * inv_tile_w - 0.5f;
    const int left = cvFloor(txf);
    right_weight_[x] = txf - left;
    left_weight_[x] = 1.0f - right_weight_[x];
    if (spans_.empty() || spans_.back().left_tile != left) {
      spans_.push_back({x, x, left, std::max(left, 0) * kBins,
                        std::min(left + 1, tiles_ - 1) * kBins});
    }
    spans_.back().end = x + 1;
  }
  const size_t row_table_size = static_cast<size_t>(tiles_) * kBins;
  row_tables_.resize(row_table_size);
  // Local pointers: members read through `this` would be reloaded after every store.
  float* row_tables = row_tables_.data();
  const float* left_weight = left_weight_.data();
  const float* right_weight = right_weight_.data();
  for (int y = 0; y < src.rows; ++y) {
    const float tyf = y * inv_tile_h - 0.5f;
    const int top = cvFloor(tyf);
    const float bottom_weight = tyf - top;
    const float top_weight = 1.0f - bottom_weight;
    const float* top_tables = &tables_[static_cast<size_t>(std::max(top, 0)) * row_table_size];
    const float* bottom_tables =
        &tables_[static_cast<size_t>(std::min(top + 1, tiles_ - 1)) * row_table_size];
    blendRowTables(top_tables, bottom_tables, top_weight, bottom_weight, row_table_size,
                   row_tables);
    const uchar* in = src.ptr<uchar>(y);
    uchar* out = dst.ptr<uchar>(y);
    for (const ColumnSpan& span : spans_) {
      blendPixels(row_tables + span.left_offset, row_tables + span.right_offset, left_weight,
                  right_weight, in, span.begin, span.end, out);
    }
  }
}

}  // namespace feature_tracker
