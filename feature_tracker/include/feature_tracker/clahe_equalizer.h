// Contrast-limited adaptive histogram equalization (CLAHE) of 8-bit grey images, as
// cv::createCLAHE(clip_limit, tiles)->apply() computes it: per-tile histograms clipped at
// clip_limit x the mean bin count with the excess spread evenly, cumulative-histogram look-up
// tables, bilinear blending of the four nearest tiles' tables.
//
// The tables are identical to OpenCV's. The blending is reordered for speed: per image row the
// two tile rows' tables are blended vertically once (tiles x 256 values), leaving two look-ups
// per pixel instead of four. Float rounding then differs from OpenCV's in rare pixels by at most
// one grey level (measured by the test).
#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace feature_tracker {

class ClaheEqualizer {
 public:
  // clip_limit > 0 (3 in VINS-Mono); tiles: tiles per row and per column (8 in VINS-Mono).
  // Throws std::invalid_argument otherwise.
  ClaheEqualizer(double clip_limit, int tiles);

  // src: CV_8UC1 with at least `tiles` rows and columns; dst must not share src's data.
  // Throws std::invalid_argument otherwise.
  void apply(const cv::Mat& src, cv::Mat& dst);

 private:
  void buildLookUpTables(const cv::Mat& src);
  void blendTables(const cv::Mat& src, cv::Mat& dst);

  double clip_limit_;
  int tiles_;
  cv::Size tile_size_;
  cv::Mat padded_;                     // src extended to a multiple of the tile count
  std::vector<float> tables_;          // tiles x tiles tables of 256 grey levels, row-major tiles
  std::vector<float> row_tables_;      // one image row: tiles tables blended vertically
  struct ColumnSpan {
    int begin, end;                  // columns [begin, end)
    int left_tile;                   // tile whose centre is at or left of the span (-1: none)
    int left_offset, right_offset;   // of the two tables blended, in a row's tables
  };
  std::vector<ColumnSpan> spans_;
  std::vector<float> left_weight_, right_weight_;  // per column
};

}  // namespace feature_tracker
