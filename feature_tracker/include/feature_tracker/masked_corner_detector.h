// Shi-Tomasi corner selection that only pays for the image parts a mask leaves open.
//
// Selects the same corners as cv::goodFeaturesToTrack(image, corners, max_corners, quality_level,
// min_distance, mask) with its defaults (3x3 block, 3x3 Sobel, no Harris): minimum-eigenvalue
// response, threshold = quality_level x the largest response inside the mask, 3x3 local maxima,
// strongest first, greedy minimum distance. The response is computed only in the tiles that hold
// an unmasked pixel; in tracking most of the image is masked by the existing features, so this
// costs a fraction of the full-image response (the dominant cost of goodFeaturesToTrack).
#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace feature_tracker {

class MaskedCornerDetector {
 public:
  struct Options {
    double quality_level = 0.01;  // fraction of the strongest response a corner must exceed
    double min_distance = 30.0;   // least distance (px) between two returned corners
    int tile_size = 32;           // granularity (px) at which masked-out areas are skipped
  };

  explicit MaskedCornerDetector(const Options& options);

  // image: CV_8UC1. mask: empty (whole image) or CV_8UC1 of the image size, 0 = no corner there.
  // Returns at most max_corners corners (integer pixel positions), strongest first.
  // Throws std::invalid_argument on a wrong image/mask type or size.
  void detect(const cv::Mat& image, const cv::Mat& mask, int max_corners,
              std::vector<cv::Point2f>& corners);

  const Options& options() const { return options_; }

 private:
  struct Candidate {
    float response;
    int y;
    int x;
  };

  void computeResponseInOpenTiles(const cv::Mat& image, const cv::Mat& mask);
  float largestOpenResponse(const cv::Mat& mask) const;
  void collectLocalMaxima(const cv::Mat& mask, float threshold);
  void selectSpreadCorners(int max_corners, std::vector<cv::Point2f>& corners);

  Options options_;
  cv::Mat response_;                  // CV_32F, image size; valid in open tiles (+1 px)
  cv::Mat tile_response_;             // scratch for one run of open tiles
  std::vector<cv::Rect> open_tiles_;  // tiles with at least one unmasked pixel
  std::vector<Candidate> candidates_;
  std::vector<int> cell_first_;    // per grid cell: index of a kept corner, -1 = none
  std::vector<int> next_in_cell_;  // per kept corner: next kept corner in its cell
};

}  // namespace feature_tracker
