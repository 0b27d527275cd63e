// Shi-Tomasi corner selection that only pays for the image parts a mask leaves open.
//
// Selects the corners cv::goodFeaturesToTrack(image, corners, max_corners, quality_level,
// min_distance, mask) selects with its defaults (3x3 Sobel, 3x3 block, no Harris): minimum
// eigenvalue of the gradient covariance, threshold = quality_level x the largest value inside the
// mask, 3x3 local maxima, strongest first, greedy minimum distance. The difference is cost: the
// eigenvalue is computed only at unmasked pixels and their neighbours, from exact integer
// gradient sums. In tracking the existing features mask most of the image, and the full-image
// eigenvalue map is the dominant cost of goodFeaturesToTrack.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace feature_tracker {

class MaskedCornerDetector {
 public:
  struct Options {
    double quality_level = 0.01;  // fraction of the strongest response a corner must exceed
    double min_distance = 30.0;   // least distance (px) between two returned corners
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

  // Minimum eigenvalue at every pixel of `needed_`; returns the largest one at an open pixel.
  float computeResponse(const cv::Mat& mask);
  void computeRowSpan(int y, int begin, int end, const uchar* mask_row, float& largest);
  void collectLocalMaxima(const cv::Mat& mask, float threshold);
  void selectSpreadCorners(int max_corners, std::vector<cv::Point2f>& corners);

  Options options_;
  cv::Mat grad_x_, grad_y_;  // CV_16S Sobel gradients
  cv::Mat needed_;           // CV_8U: open pixels and their 8 neighbours
  cv::Mat response_;         // CV_32F: valid where needed_
  std::vector<int32_t> column_xx_, column_xy_, column_yy_;  // 3-row sums of gradient products
  std::vector<uchar> local_maximum_;  // scratch: per column of a row, 1 = candidate
  std::vector<Candidate> candidates_;
  std::vector<int> cell_first_;    // per grid cell: index of a kept corner, -1 = none
  std::vector<int> next_in_cell_;  // per kept corner: next kept corner in its cell
};

}  // namespace feature_tracker
