// MaskedCornerDetector selects the corners cv::goodFeaturesToTrack selects (same quality level,
// minimum distance and mask) on real images, while computing the response only where needed.
#include "feature_tracker/masked_corner_detector.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <stdexcept>
#include <utility>

#include "euroc_images.h"

namespace feature_tracker {
namespace {

using PixelSet = std::set<std::pair<int, int>>;

PixelSet toSet(const std::vector<cv::Point2f>& corners) {
  PixelSet s;
  for (const auto& c : corners) s.insert({cvRound(c.x), cvRound(c.y)});
  return s;
}

// A tracker-like mask: discs of radius `radius` around the strongest `count` corners.
cv::Mat discMask(const cv::Mat& image, int count, int radius) {
  std::vector<cv::Point2f> existing;
  cv::goodFeaturesToTrack(image, existing, count, 0.01, radius);
  cv::Mat mask(image.size(), CV_8UC1, cv::Scalar(255));
  for (const auto& p : existing) cv::circle(mask, p, radius, cv::Scalar(0), cv::FILLED);
  return mask;
}

TEST(MaskedCornerDetector, MatchesGoodFeaturesToTrackOnRealImages) {
  const auto images = testing::listEurocImages();
  if (images.empty()) GTEST_SKIP() << "no EuRoC images under " << testing::eurocCam0Dir();
  MaskedCornerDetector::Options options;
  options.quality_level = 0.01;
  options.min_distance = 30;
  MaskedCornerDetector detector(options);

  int compared = 0, identical = 0, opencv_total = 0, ours_total = 0;
  double worst_frame_agreement = 1.0;
  for (size_t k = 0; k < images.size(); k += 10) {
    const cv::Mat image = cv::imread(images[k].path, cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(image.empty()) << images[k].path;
    cv::Mat fisheye(image.size(), CV_8UC1, cv::Scalar(0));
    cv::ellipse(fisheye, cv::Point(376, 240), cv::Size(360, 230), 0, 0, 360, cv::Scalar(255),
                cv::FILLED);
    struct Case {
      cv::Mat mask;
      int max_corners;
    };
    const std::vector<Case> cases = {{cv::Mat(), 150},
                                     {discMask(image, 120, 30), 30},
                                     {discMask(image, 140, 30), 10},
                                     {discMask(image, 60, 30) & fisheye, 90}};
    for (const Case& c : cases) {
      std::vector<cv::Point2f> expected, ours;
      cv::goodFeaturesToTrack(image, expected, c.max_corners, 0.01, 30, c.mask);
      detector.detect(image, c.mask, c.max_corners, ours);
      const PixelSet a = toSet(expected), b = toSet(ours);
      int common = 0;
      for (const auto& p : b) common += a.count(p) ? 1 : 0;
      const double agreement =
          static_cast<double>(common) / std::max<size_t>(1, std::max(a.size(), b.size()));
      worst_frame_agreement = std::min(worst_frame_agreement, agreement);
      identical += common;
      compared += static_cast<int>(std::max(a.size(), b.size()));
      opencv_total += static_cast<int>(a.size());
      ours_total += static_cast<int>(b.size());
      // Every corner obeys the mask and the spacing.
      for (size_t i = 0; i < ours.size(); ++i) {
        if (!c.mask.empty()) {
          EXPECT_NE(c.mask.at<uchar>(cv::Point(ours[i])), 0);
        }
        for (size_t j = 0; j < i; ++j) EXPECT_GE(cv::norm(ours[i] - ours[j]), 30.0 - 1e-9);
      }
      EXPECT_LE(static_cast<int>(ours.size()), c.max_corners);
    }
  }
  const double agreement = static_cast<double>(identical) / compared;
  std::printf("  figure: corners identical to goodFeaturesToTrack = %.4f (%d of %d; OpenCV %d, "
              "ours %d) (threshold 0.98)\n",
              agreement, identical, compared, opencv_total, ours_total);
  std::printf("  figure: worst single-call agreement = %.3f (threshold 0.9)\n",
              worst_frame_agreement);
  EXPECT_GT(compared, 1000);
  EXPECT_GE(agreement, 0.98);
  EXPECT_GE(worst_frame_agreement, 0.9);
}

TEST(MaskedCornerDetector, FullyMaskedImageGivesNothing) {
  cv::Mat image(100, 120, CV_8UC1);
  cv::randu(image, 0, 255);
  MaskedCornerDetector detector(MaskedCornerDetector::Options{});
  std::vector<cv::Point2f> corners;
  detector.detect(image, cv::Mat::zeros(image.size(), CV_8UC1), 50, corners);
  std::printf("  figure: corners in a fully masked image = %zu (threshold 0)\n", corners.size());
  EXPECT_TRUE(corners.empty());
  detector.detect(image, cv::Mat(), 0, corners);
  EXPECT_TRUE(corners.empty());
}

TEST(MaskedCornerDetector, FlatImageGivesNothing) {
  const cv::Mat image(64, 64, CV_8UC1, cv::Scalar(90));
  MaskedCornerDetector detector(MaskedCornerDetector::Options{});
  std::vector<cv::Point2f> corners;
  detector.detect(image, cv::Mat(), 10, corners);
  std::printf("  figure: corners in a flat image = %zu (threshold 0)\n", corners.size());
  EXPECT_TRUE(corners.empty());
}

TEST(MaskedCornerDetector, FindsTheCornersOfASquare) {
  cv::Mat image(120, 160, CV_8UC1, cv::Scalar(20));
  cv::rectangle(image, cv::Rect(50, 40, 50, 40), cv::Scalar(220), cv::FILLED);
  MaskedCornerDetector::Options options;
  options.min_distance = 10;
  MaskedCornerDetector detector(options);
  std::vector<cv::Point2f> corners;
  detector.detect(image, cv::Mat(), 4, corners);
  ASSERT_EQ(corners.size(), 4u);
  const std::vector<cv::Point2f> truth = {{50, 40}, {99, 40}, {50, 79}, {99, 79}};
  double worst = 0.0;
  for (const auto& t : truth) {
    double best = 1e9;
    for (const auto& c : corners) best = std::min(best, cv::norm(c - t));
    worst = std::max(worst, best);
  }
  std::printf("  figure: square corner localisation error = %.2f px (threshold 2)\n", worst);
  EXPECT_LE(worst, 2.0);
}

TEST(MaskedCornerDetector, RejectsBadInput) {
  EXPECT_THROW(MaskedCornerDetector({0.0, 30.0}), std::invalid_argument);
  EXPECT_THROW(MaskedCornerDetector({1.0, 30.0}), std::invalid_argument);
  EXPECT_THROW(MaskedCornerDetector({0.01, -1.0}), std::invalid_argument);
  MaskedCornerDetector detector(MaskedCornerDetector::Options{});
  std::vector<cv::Point2f> corners;
  EXPECT_THROW(detector.detect(cv::Mat(), cv::Mat(), 5, corners), std::invalid_argument);
  EXPECT_THROW(detector.detect(cv::Mat(10, 10, CV_8UC3), cv::Mat(), 5, corners),
               std::invalid_argument);
  EXPECT_THROW(detector.detect(cv::Mat(10, 10, CV_8UC1), cv::Mat(9, 10, CV_8UC1), 5, corners),
               std::invalid_argument);
}

}  // namespace
}  // namespace feature_tracker
