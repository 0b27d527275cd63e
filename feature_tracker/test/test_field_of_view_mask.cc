// makeFieldOfViewMask: the generated fisheye mask opens exactly the pixels whose rays lie within
// the angle limit (checked against each model's closed-form image radius of that angle), masks the
// corners a wide lens does not reach, and keeps the image centre open.
#include "feature_tracker/field_of_view_mask.h"

#include <camera_model/kannala_brandt_camera.h>
#include <camera_model/mei_camera.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace feature_tracker {
namespace {

// The TUM VI cam0 equidistant calibration (512x512, ~190 deg lens).
camera_model::KannalaBrandtCamera tumViCamera() {
  camera_model::KannalaBrandtParameters p;
  p.image_width = 512;
  p.image_height = 512;
  p.k2 = 0.0034823894022493434;
  p.k3 = 0.0007150348452162257;
  p.k4 = -0.0020532361418706202;
  p.k5 = 0.00020293673591811182;
  p.mu = 190.97847715128717;
  p.mv = 190.9733070521226;
  p.u0 = 254.93170605935475;
  p.v0 = 256.8974428996504;
  return camera_model::KannalaBrandtCamera(p);
}

camera_model::MeiCamera meiCamera(double k1, double k2, double p1, double p2) {
  camera_model::MeiParameters p;
  p.image_width = 752;
  p.image_height = 480;
  p.xi = 1.0;
  p.k1 = k1;
  p.k2 = k2;
  p.p1 = p1;
  p.p2 = p2;
  p.gamma1 = 460.0;
  p.gamma2 = 460.0;
  p.u0 = 376.0;
  p.v0 = 240.0;
  return camera_model::MeiCamera(p);
}

double openFraction(const cv::Mat& mask) {
  return cv::countNonZero(mask) / static_cast<double>(mask.total());
}

// The mask a disc of `radius_px` (elliptic with the two focal lengths) about (u0, v0) gives,
// shrunk by the border: what the generator must produce for a radially symmetric model.
cv::Mat expectedDiscMask(cv::Size size, double u0, double v0, double radius_x, double radius_y,
                         int border) {
  cv::Mat mask(size, CV_8UC1, cv::Scalar(0));
  for (int y = border; y < size.height - border; ++y) {
    for (int x = border; x < size.width - border; ++x) {
      const double dx = (x - u0) / (radius_x - border);
      const double dy = (y - v0) / (radius_y - border);
      if (dx * dx + dy * dy < 1.0) mask.at<uchar>(y, x) = 255;
    }
  }
  return mask;
}

// Share of the pixels where the two masks disagree.
double disagreement(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat differ = a != b;
  return cv::countNonZero(differ) / static_cast<double>(a.total());
}

TEST(FieldOfViewMask, KannalaBrandtOpensTheDiscOfTheAngleLimit) {
  const camera_model::KannalaBrandtCamera camera = tumViCamera();
  const FieldOfViewMaskOptions options;
  const cv::Mat mask = makeFieldOfViewMask(camera, options);
  ASSERT_EQ(mask.type(), CV_8UC1);
  ASSERT_EQ(mask.size(), cv::Size(512, 512));
  // Equidistant model: the angle limit is a circle of radius theta_d(limit) focal lengths.
  const double theta_d = camera.distortedRadius(options.max_angle_deg * M_PI / 180.0);
  const auto& p = camera.parameters();
  const cv::Mat expected = expectedDiscMask(mask.size(), p.u0, p.v0, p.mu * theta_d,
                                            p.mv * theta_d, options.border_px);
  const double differ = disagreement(mask, expected);
  std::printf("  figure: KB mask open fraction = %.4f (disc of %.1f px: %.4f), disagreeing "
              "pixels %.5f (max 0.002)\n",
              openFraction(mask), p.mu * theta_d, openFraction(expected), differ);
  EXPECT_LT(differ, 0.002);  // only the rim pixels, where the erosion's disc is discrete
  EXPECT_EQ(mask.at<uchar>(256, 255), 255) << "centre";
  for (const cv::Point corner : {cv::Point(0, 0), cv::Point(511, 0), cv::Point(0, 511),
                                 cv::Point(511, 511), cv::Point(40, 40), cv::Point(470, 470)}) {
    EXPECT_EQ(mask.at<uchar>(corner), 0) << corner;
  }
  EXPECT_GT(openFraction(mask), 0.58);
  EXPECT_LT(openFraction(mask), 0.68);
}

TEST(FieldOfViewMask, MeiWithoutDistortionOpensTheDiscOfTheAngleLimit) {
  const camera_model::MeiCamera camera = meiCamera(0, 0, 0, 0);
  const FieldOfViewMaskOptions options;
  const cv::Mat mask = makeFieldOfViewMask(camera, options);
  // xi = 1: a ray at theta lands at gamma * sin(theta) / (cos(theta) + 1) = gamma * tan(theta / 2).
  const double radius = 460.0 * std::tan(options.max_angle_deg * M_PI / 180.0 / 2.0);
  const cv::Mat expected =
      expectedDiscMask(mask.size(), 376.0, 240.0, radius, radius, options.border_px);
  const double differ = disagreement(mask, expected);
  std::printf("  figure: MEI mask open fraction = %.4f (disc of %.1f px: %.4f), disagreeing "
              "pixels %.5f (max 0.002)\n",
              openFraction(mask), radius, openFraction(expected), differ);
  EXPECT_LT(differ, 0.002);
  EXPECT_EQ(mask.at<uchar>(240, 376), 255);
  EXPECT_EQ(mask.at<uchar>(0, 0), 0);
  EXPECT_EQ(mask.at<uchar>(479, 751), 0);
}

TEST(FieldOfViewMask, MeiWithDistortionMasksCornersAndTheImageBorder) {
  const camera_model::MeiCamera camera = meiCamera(-0.1, 0.02, 0.0005, -0.0003);
  FieldOfViewMaskOptions options;
  const cv::Mat mask = makeFieldOfViewMask(camera, options);
  const double fraction = openFraction(mask);
  std::printf("  figure: distorted MEI mask open fraction = %.4f (0.6..0.8)\n", fraction);
  EXPECT_GT(fraction, 0.6);
  EXPECT_LT(fraction, 0.8);
  EXPECT_EQ(mask.at<uchar>(240, 376), 255);
  for (const cv::Point corner :
       {cv::Point(0, 0), cv::Point(751, 0), cv::Point(0, 479), cv::Point(751, 479)}) {
    EXPECT_EQ(mask.at<uchar>(corner), 0) << corner;
  }
  // The border: the middle of the top and bottom edges is inside the angle limit but within
  // border_px of the image edge.
  EXPECT_EQ(mask.at<uchar>(2, 376), 0);
  EXPECT_EQ(mask.at<uchar>(477, 376), 0);
  EXPECT_EQ(mask.at<uchar>(options.border_px + 2, 376), 255);
  EXPECT_EQ(mask.at<uchar>(479 - options.border_px - 2, 376), 255);
  // Every open pixel sees within the angle limit (checked by lifting it).
  int too_wide = 0;
  Eigen::Vector3d ray;
  for (int y = 0; y < mask.rows; ++y) {
    for (int x = 0; x < mask.cols; ++x) {
      if (!mask.at<uchar>(y, x)) continue;
      camera.liftSphere(Eigen::Vector2d(x, y), ray);
      if (std::acos(ray.normalized().z()) > options.max_angle_deg * M_PI / 180.0) ++too_wide;
    }
  }
  EXPECT_EQ(too_wide, 0);
}

TEST(FieldOfViewMask, WiderLimitOpensMore) {
  const camera_model::KannalaBrandtCamera camera = tumViCamera();
  FieldOfViewMaskOptions narrow;
  narrow.max_angle_deg = 60.0;
  FieldOfViewMaskOptions wide;
  wide.max_angle_deg = 89.0;
  const double narrow_fraction = openFraction(makeFieldOfViewMask(camera, narrow));
  const double wide_fraction = openFraction(makeFieldOfViewMask(camera, wide));
  std::printf("  figure: KB open fraction at 60 deg %.4f, at 89 deg %.4f\n", narrow_fraction,
              wide_fraction);
  EXPECT_LT(narrow_fraction + 0.2, wide_fraction);
}

}  // namespace
}  // namespace feature_tracker
