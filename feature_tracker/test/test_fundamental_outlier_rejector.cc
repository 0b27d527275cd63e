// FundamentalOutlierRejector: on a rigid scene seen from two poses, tracks corrupted across
// their epipolar line are rejected and the consistent ones kept.
#include "feature_tracker/fundamental_outlier_rejector.h"

#include <algorithm>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <random>
#include <stdexcept>

namespace feature_tracker {
namespace {

struct TwoViews {
  std::vector<Eigen::Vector2d> previous, current;
  std::vector<bool> corrupted;
};

// Points 2-10 m ahead seen before and after a motion (R, t) of the camera; a fraction of the
// current observations is pushed `corruption_px` (virtual px) across the true epipolar line.
TwoViews makeViews(int n, double outlier_fraction, double noise_px, std::mt19937& rng) {
  const double f = FundamentalOutlierRejector::kVirtualFocalLength;
  std::uniform_real_distribution<double> unit(-1.0, 1.0), depth(2.0, 10.0), u01(0.0, 1.0),
      corruption(4.0, 20.0);
  std::normal_distribution<double> noise(0.0, noise_px / f);
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.05, Eigen::Vector3d(0.2, 1.0, 0.1).normalized()).toRotationMatrix();
  const Eigen::Vector3d t(0.3, -0.05, 0.1);  // previous-to-current camera motion
  // Essential matrix of x_cur^T E x_prev = 0 with X_cur = R X_prev + t.
  Eigen::Matrix3d t_hat;
  t_hat << 0, -t.z(), t.y(), t.z(), 0, -t.x(), -t.y(), t.x(), 0;
  const Eigen::Matrix3d E = t_hat * R;
  TwoViews v;
  while (static_cast<int>(v.previous.size()) < n) {
    const double z = depth(rng);
    const Eigen::Vector3d X(unit(rng) * 0.7 * z, unit(rng) * 0.45 * z, z);
    const Eigen::Vector3d Xc = R * X + t;
    if (Xc.z() < 0.5) continue;
    Eigen::Vector2d prev = X.head<2>() / X.z(), cur = Xc.head<2>() / Xc.z();
    prev += Eigen::Vector2d(noise(rng), noise(rng));
    cur += Eigen::Vector2d(noise(rng), noise(rng));
    const bool corrupt = u01(rng) < outlier_fraction;
    if (corrupt) {
      // Move along the normal of the epipolar line l = E x_prev in the current image.
      const Eigen::Vector3d l = E * Eigen::Vector3d(prev.x(), prev.y(), 1.0);
      const Eigen::Vector2d normal = l.head<2>().normalized();
      cur += (u01(rng) < 0.5 ? -1.0 : 1.0) * corruption(rng) / f * normal;
    }
    v.previous.push_back(prev);
    v.current.push_back(cur);
    v.corrupted.push_back(corrupt);
  }
  return v;
}

TEST(FundamentalOutlierRejector, RejectsCorruptedTracks) {
  std::mt19937 rng(42);
  FundamentalOutlierRejector rejector(1.0, cv::Size(752, 480));
  int corrupted = 0, corrupted_rejected = 0, clean = 0, clean_kept = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const TwoViews v = makeViews(150, 0.2, 0.2, rng);
    std::vector<uchar> inliers;
    const int count = rejector.findInliers(v.previous, v.current, inliers);
    ASSERT_EQ(inliers.size(), v.previous.size());
    int counted = 0;
    for (size_t i = 0; i < inliers.size(); ++i) {
      counted += inliers[i];
      if (v.corrupted[i]) {
        ++corrupted;
        corrupted_rejected += inliers[i] ? 0 : 1;
      } else {
        ++clean;
        clean_kept += inliers[i] ? 1 : 0;
      }
    }
    EXPECT_EQ(count, counted);
  }
  const double recall = static_cast<double>(corrupted_rejected) / corrupted;
  const double kept = static_cast<double>(clean_kept) / clean;
  std::printf("  figure: corrupted tracks rejected = %.4f of %d (threshold 0.99)\n", recall,
              corrupted);
  std::printf("  figure: clean tracks (0.2 px noise) kept = %.4f of %d (threshold 0.98)\n", kept,
              clean);
  EXPECT_GE(recall, 0.99);
  EXPECT_GE(kept, 0.98);
}

TEST(FundamentalOutlierRejector, KeepsEverythingBelowEightPairs) {
  std::mt19937 rng(1);
  TwoViews v = makeViews(7, 0.5, 0.0, rng);
  FundamentalOutlierRejector rejector(1.0, cv::Size(752, 480));
  std::vector<uchar> inliers;
  const int count = rejector.findInliers(v.previous, v.current, inliers);
  std::printf("  figure: pairs kept out of 7 = %d (threshold 7)\n", count);
  EXPECT_EQ(count, 7);
  EXPECT_EQ(rejector.findInliers({}, {}, inliers), 0);
  EXPECT_TRUE(inliers.empty());
}

TEST(FundamentalOutlierRejector, DegenerateInputKeepsEveryTrack) {
  // No motion at all and every point identical: no model can be fitted, so nothing can be
  // judged: every track is kept (rejecting them all would end tracking on a still camera).
  const std::vector<Eigen::Vector2d> same(20, Eigen::Vector2d(0.1, -0.2));
  FundamentalOutlierRejector rejector(1.0, cv::Size(752, 480));
  std::vector<uchar> inliers(3, 0);
  int kept = -1;
  EXPECT_NO_THROW(kept = rejector.findInliers(same, same, inliers));
  EXPECT_EQ(kept, 20);
  ASSERT_EQ(inliers.size(), same.size());
  EXPECT_EQ(std::count(inliers.begin(), inliers.end(), 1), 20);
}

TEST(FundamentalOutlierRejector, RejectsBadArguments) {
  EXPECT_THROW(FundamentalOutlierRejector(0.0, cv::Size(752, 480)), std::invalid_argument);
  FundamentalOutlierRejector rejector(1.0, cv::Size(752, 480));
  std::vector<uchar> inliers;
  EXPECT_THROW(rejector.findInliers(std::vector<Eigen::Vector2d>(9),
                                    std::vector<Eigen::Vector2d>(8), inliers),
               std::invalid_argument);
}

}  // namespace
}  // namespace feature_tracker
