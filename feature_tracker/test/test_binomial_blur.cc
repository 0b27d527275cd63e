// BinomialBlur against cv::GaussianBlur 3x3 (sigma 0, BORDER_REFLECT_101): identical to the bit on
// random images of many sizes (every rounding tie occurs), on uniform images and on a region of
// interest.
#include "feature_tracker/binomial_blur.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace feature_tracker {
namespace {

cv::Mat openCvBlur(const cv::Mat& image) {
  cv::Mat expected;
  cv::GaussianBlur(image, expected, cv::Size(3, 3), 0, 0, cv::BORDER_REFLECT_101);
  return expected;
}

void expectIdentical(const cv::Mat& image) {
  BinomialBlur blur;
  cv::Mat ours;
  blur.apply(image, ours);
  ASSERT_EQ(ours.size(), image.size());
  ASSERT_EQ(ours.type(), CV_8UC1);
  EXPECT_EQ(cv::norm(ours, openCvBlur(image), cv::NORM_INF), 0.0)
      << image.cols << "x" << image.rows;
}

TEST(BinomialBlur, MatchesOpenCvToTheBitOnRandomImages) {
  cv::RNG rng(7);
  const int sizes[][2] = {{752, 480}, {640, 480}, {33, 17}, {2, 2}, {3, 2}, {2, 5}, {1, 9},
                          {9, 1}, {1, 1}, {17, 256}};
  for (const auto& size : sizes) {
    cv::Mat image(size[1], size[0], CV_8UC1);
    rng.fill(image, cv::RNG::UNIFORM, 0, 256);
    expectIdentical(image);
    // Values around the extremes: sums at the 16-bit bounds, ties of the rounding.
    rng.fill(image, cv::RNG::UNIFORM, 250, 256);
    expectIdentical(image);
    rng.fill(image, cv::RNG::UNIFORM, 0, 3);
    expectIdentical(image);
  }
}

TEST(BinomialBlur, KeepsUniformImagesAndIsolatesRegionsOfInterest) {
  expectIdentical(cv::Mat(480, 752, CV_8UC1, cv::Scalar(255)));
  expectIdentical(cv::Mat(480, 752, CV_8UC1, cv::Scalar(0)));
  // A region of interest is blurred as an image of its own (OpenCV's BORDER_ISOLATED).
  cv::Mat large(100, 120, CV_8UC1);
  cv::RNG(3).fill(large, cv::RNG::UNIFORM, 0, 256);
  const cv::Mat roi = large(cv::Rect(10, 20, 60, 50));
  cv::Mat ours, expected;
  BinomialBlur().apply(roi, ours);
  cv::GaussianBlur(roi, expected, cv::Size(3, 3), 0, 0,
                   cv::BORDER_REFLECT_101 | cv::BORDER_ISOLATED);
  EXPECT_EQ(cv::norm(ours, expected, cv::NORM_INF), 0.0);
}

TEST(BinomialBlur, RejectsWrongInput) {
  BinomialBlur blur;
  cv::Mat out;
  EXPECT_THROW(blur.apply(cv::Mat(), out), std::invalid_argument);
  EXPECT_THROW(blur.apply(cv::Mat(4, 4, CV_8UC3, cv::Scalar::all(1)), out),
               std::invalid_argument);
  cv::Mat same(4, 4, CV_8UC1, cv::Scalar(1));
  EXPECT_THROW(blur.apply(same, same), std::invalid_argument);
}

}  // namespace
}  // namespace feature_tracker
