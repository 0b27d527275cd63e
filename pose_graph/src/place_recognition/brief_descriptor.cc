#include "pose_graph/place_recognition/brief_descriptor.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

namespace pose_graph {
namespace {

// Uniform in (0, 1] from mt19937's 32-bit output.
double uniformOpen(std::mt19937& rng) { return (static_cast<double>(rng()) + 1.0) / 4294967296.0; }

// Box-Muller: two independent standard normal samples.
std::pair<double, double> standardNormalPair(std::mt19937& rng) {
  const double radius = std::sqrt(-2.0 * std::log(uniformOpen(rng)));
  const double angle = 2.0 * M_PI * uniformOpen(rng);
  return {radius * std::cos(angle), radius * std::sin(angle)};
}

}  // namespace

std::vector<BriefTest> makeBriefPattern(const BriefParams& params) {
  if (params.patch_size < 4) {
    throw std::invalid_argument("BRIEF patch_size must be >= 4, got " +
                                std::to_string(params.patch_size));
  }
  const double sigma = params.patch_size / 5.0;
  const int half = params.patch_size / 2;
  std::mt19937 rng(params.pattern_seed);
  auto offset = [&](double sample) {
    return std::clamp(static_cast<int>(std::lround(sample * sigma)), -half, half);
  };
  std::vector<BriefTest> pattern;
  pattern.reserve(BriefDescriptor::kBits);
  while (static_cast<int>(pattern.size()) < BriefDescriptor::kBits) {
    const auto [a, b] = standardNormalPair(rng);
    const auto [c, d] = standardNormalPair(rng);
    BriefTest test{offset(a), offset(b), offset(c), offset(d)};
    if (test.x1 == test.x2 && test.y1 == test.y2) continue;  // a test of a pixel against itself
    pattern.push_back(test);
  }
  return pattern;
}

BriefExtractor::BriefExtractor(const BriefParams& params)
    : params_(params), pattern_(makeBriefPattern(params)), border_(params.patch_size / 2 + 1) {
  if (params.smoothing_kernel < 1 || params.smoothing_kernel % 2 == 0) {
    throw std::invalid_argument("BRIEF smoothing_kernel must be odd and >= 1, got " +
                                std::to_string(params.smoothing_kernel));
  }
}

std::vector<BriefDescriptor> BriefExtractor::compute(const cv::Mat& grey,
                                                     const std::vector<cv::Point2f>& points) const {
  if (grey.empty() || grey.type() != CV_8UC1) {
    throw std::invalid_argument("BriefExtractor::compute needs a non-empty CV_8UC1 image");
  }
  std::vector<BriefDescriptor> descriptors(points.size());
  if (points.empty()) return descriptors;

  cv::Mat smoothed, padded;
  const cv::Size kernel(params_.smoothing_kernel, params_.smoothing_kernel);
  cv::GaussianBlur(grey, smoothed, kernel, params_.smoothing_sigma, params_.smoothing_sigma,
                   cv::BORDER_REFLECT_101);
  cv::copyMakeBorder(smoothed, padded, border_, border_, border_, border_, cv::BORDER_REFLECT_101);

  for (size_t i = 0; i < points.size(); ++i) {
    // Far-outside points are clamped to the border: they still get a (meaningless) descriptor.
    const int u = std::clamp(static_cast<int>(std::lround(points[i].x)), 0, grey.cols - 1) + border_;
    const int v = std::clamp(static_cast<int>(std::lround(points[i].y)), 0, grey.rows - 1) + border_;
    BriefDescriptor& descriptor = descriptors[i];
    for (int bit = 0; bit < BriefDescriptor::kBits; ++bit) {
      const BriefTest& t = pattern_[bit];
      if (padded.at<uchar>(v + t.y1, u + t.x1) < padded.at<uchar>(v + t.y2, u + t.x2)) {
        descriptor.setBit(bit);
      }
    }
  }
  return descriptors;
}

}  // namespace pose_graph
