#include "pose_graph/place_recognition/loop_verification.h"

#include <camera_model/camera.h>
#include <gtest/gtest.h>

#include <random>

namespace pose_graph {
namespace {

Eigen::Matrix3d yawPitchRoll(double yaw, double pitch, double roll) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX())).toRotationMatrix();
}

camera_model::CameraPtr eurocCamera() {
  return camera_model::loadCameraFromYaml(std::string(VINS_REPO_DIR) + "/config/euroc/euroc_config.yaml");
}

TEST(LoopVerification, YawAndAngleWrapping) {
  EXPECT_NEAR(yawOf(yawPitchRoll(0.7, 0.2, -0.3)), 0.7, 1e-12);
  EXPECT_NEAR(yawOf(yawPitchRoll(-2.9, -0.4, 0.1)), -2.9, 1e-12);
  EXPECT_NEAR(wrapAngle(1.5 * M_PI), -0.5 * M_PI, 1e-12);
  EXPECT_NEAR(wrapAngle(-M_PI), M_PI, 1e-12);
  EXPECT_NEAR(wrapAngle(M_PI), M_PI, 1e-12);
  EXPECT_NEAR(wrapAngle(-7.0), -7.0 + 2 * M_PI, 1e-12);
}

TEST(LoopVerification, NearestDescriptorMatchesRespectDistanceAndRadius) {
  std::mt19937_64 rng(5);
  std::vector<BriefDescriptor> target(300);
  std::vector<cv::Point2f> target_pixels;
  for (size_t i = 0; i < target.size(); ++i) {
    for (auto& w : target[i].words) w = rng();
    target_pixels.emplace_back(static_cast<float>(i % 20) * 30.f, static_cast<float>(i / 20) * 30.f);
  }
  // Query i is target 3i with `flips` bits changed: 10 (kept), 100 (over the threshold of 80).
  std::vector<BriefDescriptor> query;
  std::vector<cv::Point2f> query_pixels;
  for (int i = 0; i < 60; ++i) {
    BriefDescriptor d = target[3 * i];
    const int flips = i < 50 ? 10 : 100;
    for (int b = 0; b < flips; ++b) d.words[b / 64] ^= std::uint64_t{1} << (b % 64);
    query.push_back(d);
    query_pixels.push_back(target_pixels[3 * i] + cv::Point2f(i % 2 ? 40.f : 5.f, 0.f));
  }
  const auto matches = matchNearestDescriptors(query, query_pixels, target, target_pixels, 80, 0.0);
  ASSERT_EQ(matches.size(), 50u);
  for (const DescriptorMatch& m : matches) {
    EXPECT_EQ(m.target, 3 * m.query);
    EXPECT_EQ(m.distance, 10);
  }
  // Within 20 px only the queries drawn 5 px from their target find it.
  const auto near = matchNearestDescriptors(query, query_pixels, target, target_pixels, 80, 20.0);
  EXPECT_EQ(near.size(), 25u);
  for (const DescriptorMatch& m : near) EXPECT_EQ(m.query % 2, 0);
}

TEST(LoopVerification, FundamentalRansacFlagsDisplacedPixels) {
  const auto camera = eurocCamera();
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> lateral(-2.5, 2.5), depth(3.0, 9.0);
  const Eigen::Matrix3d R_a_b = yawPitchRoll(0.05, -0.03, 0.02);  // camera b in camera a
  const Eigen::Vector3d t_a_b(0.6, 0.1, 0.2);
  std::vector<cv::Point2f> a, b;
  std::vector<bool> displaced;
  while (a.size() < 120) {
    const Eigen::Vector3d P_a(lateral(rng), lateral(rng) * 0.6, depth(rng));
    const Eigen::Vector3d P_b = R_a_b.transpose() * (P_a - t_a_b);
    Eigen::Vector2d pa, pb;
    camera->spaceToPlane(P_a, pa);
    camera->spaceToPlane(P_b, pb);
    if (pa.minCoeff() < 0 || pb.minCoeff() < 0 || pa.x() > 751 || pb.x() > 751 || pa.y() > 479 ||
        pb.y() > 479) continue;
    const bool outlier = a.size() % 5 == 0;
    if (outlier) pb += Eigen::Vector2d(25.0, -18.0);
    a.emplace_back(pa.x(), pa.y());
    b.emplace_back(pb.x(), pb.y());
    displaced.push_back(outlier);
  }
  const std::vector<bool> inlier = fundamentalInliers(*camera, a, b, 460.0, 1.0, 0.99);
  int kept_good = 0, kept_bad = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    if (inlier[i]) (displaced[i] ? kept_bad : kept_good)++;
  }
  EXPECT_GE(kept_good, 90);  // of 96
  EXPECT_LE(kept_bad, 1);    // of 24
  const std::vector<cv::Point2f> few(a.begin(), a.begin() + 7);
  const auto none = fundamentalInliers(*camera, few, few, 460.0, 1.0, 0.99);
  EXPECT_EQ(std::count(none.begin(), none.end(), true), 0);
}

TEST(LoopVerification, PnpRansacRecoversTheBodyPoseDespiteOutliers) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> lateral(-3.0, 3.0), depth(2.0, 10.0), noise(-0.3, 0.3);
  const Eigen::Matrix3d R_bc = yawPitchRoll(M_PI / 2, 0.02, -M_PI / 2);
  const Eigen::Vector3d t_bc(0.05, -0.02, 0.01);
  const Eigen::Matrix3d R_wb = yawPitchRoll(1.2, 0.05, -0.08);
  const Eigen::Vector3d t_wb(3.0, -1.0, 1.5);
  const Eigen::Matrix3d R_wc = R_wb * R_bc;
  const Eigen::Vector3d t_wc = t_wb + R_wb * t_bc;
  std::vector<Eigen::Vector3d> points_w;
  std::vector<Eigen::Vector2d> observations;
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d P_c(lateral(rng), lateral(rng), depth(rng));
    points_w.push_back(R_wc * P_c + t_wc);
    Eigen::Vector2d n = P_c.head<2>() / P_c.z();
    if (i % 4 == 0) n += Eigen::Vector2d(noise(rng), noise(rng));  // 25 outliers
    observations.push_back(n);
  }
  PnpSettings settings;
  const BodyPosePnpResult result =
      solveBodyPosePnpRansac(points_w, observations, yawPitchRoll(1.3, 0, 0),
                             t_wb + Eigen::Vector3d(0.3, -0.2, 0.1), R_bc, t_bc, settings);
  ASSERT_TRUE(result.success);
  EXPECT_GE(result.inliers.size(), 74u);
  EXPECT_LE(result.inliers.size(), 77u);  // an outlier may fall within 10 px by chance
  EXPECT_LT((result.t_wb - t_wb).norm(), 1e-6);
  EXPECT_LT(Eigen::AngleAxisd(result.R_wb.transpose() * R_wb).angle(), 1e-6);
  EXPECT_FALSE(solveBodyPosePnpRansac({points_w.begin(), points_w.begin() + 5},
                                      {observations.begin(), observations.begin() + 5}, R_wb,
                                      t_wb, R_bc, t_bc, settings).success);
}

}  // namespace
}  // namespace pose_graph
