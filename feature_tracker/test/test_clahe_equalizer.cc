// ClaheEqualizer against cv::CLAHE (clip 3, 8x8 tiles as in VINS-Mono, plus other settings and
// odd image sizes): at most one grey level apart, in a tiny fraction of the pixels.
#include "feature_tracker/clahe_equalizer.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "euroc_images.h"

namespace feature_tracker {
namespace {

struct Difference {
  long differing = 0;
  long pixels = 0;
  double largest = 0.0;
};

void compareWithOpenCv(const cv::Mat& image, double clip, int tiles, Difference& total) {
  cv::Mat expected, ours;
  cv::createCLAHE(clip, cv::Size(tiles, tiles))->apply(image, expected);
  ClaheEqualizer equalizer(clip, tiles);
  equalizer.apply(image, ours);
  ASSERT_EQ(ours.size(), image.size());
  ASSERT_EQ(ours.type(), CV_8UC1);
  cv::Mat diff;
  cv::absdiff(expected, ours, diff);
  double largest = 0.0;
  cv::minMaxLoc(diff, nullptr, &largest);
  total.differing += cv::countNonZero(diff);
  total.pixels += static_cast<long>(image.total());
  total.largest = std::max(total.largest, largest);
}

TEST(ClaheEqualizer, MatchesOpenCvOnRealImages) {
  const auto images = testing::listEurocImages();
  if (images.empty()) GTEST_SKIP() << "no EuRoC images under " << testing::eurocCam0Dir();
  Difference d;
  for (size_t k = 0; k < images.size(); k += 5) {
    compareWithOpenCv(cv::imread(images[k].path, cv::IMREAD_GRAYSCALE), 3.0, 8, d);
  }
  const double fraction = static_cast<double>(d.differing) / d.pixels;
  std::printf("  figure: pixels differing from cv::CLAHE(3, 8x8) = %.2e of %ld (threshold "
              "1e-3), largest difference %.0f (threshold 1)\n", fraction, d.pixels, d.largest);
  EXPECT_LE(d.largest, 1.0);
  EXPECT_LE(fraction, 1e-3);
}

TEST(ClaheEqualizer, MatchesOpenCvOnOddSizesAndSettings) {
  cv::Mat image(367, 641, CV_8UC1);
  cv::RNG rng(3);
  rng.fill(image, cv::RNG::UNIFORM, 0, 60);
  cv::circle(image, cv::Point(300, 180), 90, cv::Scalar(230), cv::FILLED);
  cv::rectangle(image, cv::Rect(20, 30, 100, 200), cv::Scalar(5), cv::FILLED);
  cv::GaussianBlur(image, image, cv::Size(0, 0), 2.0);
  struct Case {
    double clip;
    int tiles;
  };
  Difference d;
  for (const Case c : {Case{3.0, 8}, Case{2.0, 4}, Case{40.0, 8}, Case{0.5, 7}, Case{3.0, 1}}) {
    compareWithOpenCv(image, c.clip, c.tiles, d);
  }
  compareWithOpenCv(cv::Mat(48, 64, CV_8UC1, cv::Scalar(77)), 3.0, 8, d);
  const double fraction = static_cast<double>(d.differing) / d.pixels;
  std::printf("  figure: pixels differing from cv::CLAHE on odd sizes and settings = %.2e "
              "(threshold 1e-3), largest difference %.0f (threshold 1)\n", fraction, d.largest);
  EXPECT_LE(d.largest, 1.0);
  EXPECT_LE(fraction, 1e-3);
}

TEST(ClaheEqualizer, RejectsBadInput) {
  EXPECT_THROW(ClaheEqualizer(0.0, 8), std::invalid_argument);
  EXPECT_THROW(ClaheEqualizer(3.0, 0), std::invalid_argument);
  ClaheEqualizer equalizer(3.0, 8);
  cv::Mat out;
  EXPECT_THROW(equalizer.apply(cv::Mat(), out), std::invalid_argument);
  EXPECT_THROW(equalizer.apply(cv::Mat(4, 4, CV_8UC1), out), std::invalid_argument);
  EXPECT_THROW(equalizer.apply(cv::Mat(40, 40, CV_8UC3), out), std::invalid_argument);
  cv::Mat same(40, 40, CV_8UC1, cv::Scalar(1));
  EXPECT_THROW(equalizer.apply(same, same), std::invalid_argument);
}

}  // namespace
}  // namespace feature_tracker
