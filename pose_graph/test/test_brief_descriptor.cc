#include "pose_graph/place_recognition/brief_descriptor.h"

#include "place_test_data.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <random>

namespace pose_graph {
namespace {

int naiveHamming(const BriefDescriptor& a, const BriefDescriptor& b) {
  int distance = 0;
  for (int i = 0; i < BriefDescriptor::kBits; ++i) distance += a.bit(i) != b.bit(i);
  return distance;
}

cv::Mat firstEurocImage() {
  const auto paths = testing::eurocImagePaths();
  return paths.empty() ? cv::Mat() : cv::imread(paths.front(), cv::IMREAD_GRAYSCALE);
}

// Corners far enough from the border that their shifted copies see the same patch.
std::vector<cv::Point2f> interiorCorners(const cv::Mat& image) {
  std::vector<cv::Point2f> inside;
  for (const cv::Point2f& p : detectStrongestFastCorners(image, 20, 500)) {
    if (p.x > 40 && p.y > 40 && p.x < image.cols - 40 && p.y < image.rows - 40) inside.push_back(p);
  }
  return inside;
}

TEST(BriefDescriptor, HammingDistanceIsThePopcountOfTheXor) {
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 200; ++trial) {
    BriefDescriptor a, b;
    for (int w = 0; w < 4; ++w) {
      a.words[w] = rng();
      b.words[w] = trial % 2 ? a.words[w] ^ (rng() & rng()) : rng();
    }
    EXPECT_EQ(hammingDistance(a, b), naiveHamming(a, b));
    EXPECT_EQ(hammingDistance(a, a), 0);
  }
}

TEST(BriefDescriptor, PatternIsDeterministicAndInsideThePatch) {
  BriefParams params;
  const auto first = makeBriefPattern(params);
  const auto again = makeBriefPattern(params);
  ASSERT_EQ(first.size(), 256u);
  int same_as_other_seed = 0;
  params.pattern_seed += 1;
  const auto other = makeBriefPattern(params);
  const int half = params.patch_size / 2;
  double spread = 0.0;
  for (size_t i = 0; i < first.size(); ++i) {
    EXPECT_EQ(first[i].x1, again[i].x1);
    EXPECT_EQ(first[i].y2, again[i].y2);
    for (int c : {first[i].x1, first[i].y1, first[i].x2, first[i].y2}) {
      EXPECT_LE(std::abs(c), half);
      spread += c * c;
    }
    EXPECT_FALSE(first[i].x1 == first[i].x2 && first[i].y1 == first[i].y2);
    same_as_other_seed += first[i].x1 == other[i].x1 && first[i].y1 == other[i].y1 &&
                          first[i].x2 == other[i].x2 && first[i].y2 == other[i].y2;
  }
  EXPECT_LT(same_as_other_seed, 10);
  // Gaussian of sigma S/5 (clipped): the RMS offset is close to 48 / 5 = 9.6 px.
  const double rms = std::sqrt(spread / (4.0 * first.size()));
  EXPECT_NEAR(rms, params.patch_size / 5.0, 1.5);
}

TEST(BriefDescriptor, ShiftedAndBrighterImageGivesCloseDescriptorsAndOtherPointsFarOnes) {
  const cv::Mat image = firstEurocImage();
  if (image.empty()) GTEST_SKIP() << "no EuRoC images in " << testing::eurocImageDir();
  const std::vector<cv::Point2f> points = interiorCorners(image);
  ASSERT_GT(points.size(), 200u);

  // 3 px right, 2 px down (exact copy) and a gain/offset brightness change.
  const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, 3, 0, 1, 2);
  cv::Mat shifted;
  cv::warpAffine(image, shifted, shift, image.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  shifted.convertTo(shifted, CV_8U, 0.85, 20.0);
  std::vector<cv::Point2f> shifted_points;
  for (const auto& p : points) shifted_points.push_back(p + cv::Point2f(3, 2));

  const BriefExtractor brief;
  const auto original = brief.compute(image, points);
  const auto moved = brief.compute(shifted, shifted_points);
  double same_point = 0.0, other_point = 0.0;
  int nearest_is_itself = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    same_point += hammingDistance(original[i], moved[i]);
    other_point += hammingDistance(original[i], moved[(i * 7 + 13) % points.size()]);
    int best = -1, best_distance = 1000;
    for (size_t j = 0; j < moved.size(); ++j) {
      const int d = hammingDistance(original[i], moved[j]);
      if (d < best_distance) best_distance = d, best = static_cast<int>(j);
    }
    nearest_is_itself += best == static_cast<int>(i);
  }
  same_point /= points.size();
  other_point /= points.size();
  EXPECT_LT(same_point, 12.0);
  EXPECT_GT(other_point, 80.0);
  EXPECT_GT(nearest_is_itself, 0.9 * points.size());
}

TEST(BriefDescriptor, SubPixelShiftAndNoiseKeepDescriptorsCloserThanTheMatchThreshold) {
  const cv::Mat image = firstEurocImage();
  if (image.empty()) GTEST_SKIP() << "no EuRoC images in " << testing::eurocImageDir();
  const std::vector<cv::Point2f> points = interiorCorners(image);
  const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, 1.4, 0, 1, -2.3);
  cv::Mat shifted, noise(image.size(), CV_16S);
  cv::warpAffine(image, shifted, shift, image.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  cv::randn(noise, 0, 3);
  shifted.convertTo(shifted, CV_16S);
  shifted += noise;
  shifted.convertTo(shifted, CV_8U);
  std::vector<cv::Point2f> shifted_points;
  for (const auto& p : points) shifted_points.push_back(p + cv::Point2f(1.4f, -2.3f));

  const BriefExtractor brief;
  const auto original = brief.compute(image, points);
  const auto moved = brief.compute(shifted, shifted_points);
  int below_match_threshold = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    below_match_threshold += hammingDistance(original[i], moved[i]) < 80;
  }
  EXPECT_GT(below_match_threshold, 0.95 * points.size());
}

TEST(BriefDescriptor, BorderPointsGetDescriptorsAndBadImagesThrow) {
  cv::Mat image(60, 80, CV_8UC1);
  cv::randu(image, 0, 255);
  const BriefExtractor brief;
  const auto descriptors = brief.compute(image, {{0, 0}, {79, 59}, {-30, 200}, {40, 30}});
  ASSERT_EQ(descriptors.size(), 4u);
  EXPECT_EQ(descriptors[2], brief.compute(image, {{0, 59}})[0]);  // clamped into the image
  EXPECT_THROW(brief.compute(cv::Mat(), {{1, 1}}), std::invalid_argument);
  EXPECT_THROW(brief.compute(cv::Mat(10, 10, CV_32F), {{1, 1}}), std::invalid_argument);
  BriefParams even_kernel;
  even_kernel.smoothing_kernel = 4;
  EXPECT_THROW(BriefExtractor{even_kernel}, std::invalid_argument);
}

}  // namespace
}  // namespace pose_graph
