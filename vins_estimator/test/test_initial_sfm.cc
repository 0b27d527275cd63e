// Vision-only SfM: five-point + PnP + bundle adjustment on simulated windows, the bundle
// adjustment's analytic Jacobians against numeric ones, and clean refusals.
#include "simulated_window.h"
#include "vins_estimator/feature_manager.h"
#include "vins_estimator/initial/initial_sfm.h"
#include "vins_estimator/initial/relative_pose.h"
#include "vins_estimator/initial/sfm_reprojection_cost.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

namespace vins_estimator {
namespace {

using testing::SimulatedWindow;
using testing::SimulationOptions;
using testing::rotationErrorDeg;
using testing::simulateWindow;

std::vector<SfmFeature> sfmInput(const SimulatedWindow& window) {
  FeatureManager manager;
  for (int k = 0; k < window.options.num_frames; ++k) {
    manager.addFeaturesCheckParallax(k, window.frames[k].features, 0.0);
  }
  return sfmFeaturesFrom(manager);
}

struct SfmErrors {
  double max_rotation_deg = 0.0;
  double max_position_relative = 0.0;  // |s p - p_true| / |p_true(newest)|
  double max_point_relative = 0.0;
};

// Compares the SfM (in camera l, unit baseline to the newest frame) with the truth.
SfmErrors compareWithTruth(const SimulatedWindow& window, const SfmResult& sfm) {
  SfmErrors e;
  const int l = sfm.reference_frame;
  const int newest = window.options.num_frames - 1;
  const CameraPose ref = window.camera(l);
  auto inReference = [&](const Eigen::Vector3d& world) {
    return Eigen::Vector3d(ref.R_wc.transpose() * (world - ref.p_wc));
  };
  const double baseline = inReference(window.camera(newest).p_wc).norm();
  const double scale = baseline / sfm.p_lc[newest].norm();
  for (int k = 0; k <= newest; ++k) {
    const CameraPose c = window.camera(k);
    e.max_rotation_deg = std::max(
        e.max_rotation_deg, rotationErrorDeg(sfm.R_lc[k], ref.R_wc.transpose() * c.R_wc));
    e.max_position_relative =
        std::max(e.max_position_relative,
                 (scale * sfm.p_lc[k] - inReference(c.p_wc)).norm() / baseline);
  }
  for (const auto& [id, X] : sfm.points) {
    const Eigen::Vector3d truth = inReference(window.landmarks.at(id));
    e.max_point_relative =
        std::max(e.max_point_relative, (scale * X - truth).norm() / truth.norm());
  }
  return e;
}

TEST(InitialSfM, NoiseFreeWindowIsRecoveredUpToScale) {
  const SimulatedWindow window = simulateWindow(SimulationOptions());
  const SfmResult sfm = InitialSfM().reconstruct(kWindowFrames, sfmInput(window));
  ASSERT_TRUE(sfm.success) << sfm.reason;
  const SfmErrors e = compareWithTruth(window, sfm);
  std::printf("  figure: reference frame = %d, points = %zu, observations = %d\n",
              sfm.reference_frame, sfm.points.size(), sfm.observation_count);
  std::printf("  figure: final reprojection RMS = %.2e px (threshold 1e-4)\n", sfm.final_rms_px);
  std::printf("  figure: max rotation error = %.2e deg (threshold 1e-4)\n", e.max_rotation_deg);
  std::printf("  figure: max position error / baseline = %.2e (threshold 1e-5)\n",
              e.max_position_relative);
  EXPECT_LT(sfm.final_rms_px, 1e-4);
  EXPECT_LT(e.max_rotation_deg, 1e-4);
  EXPECT_LT(e.max_position_relative, 1e-5);
  EXPECT_LT(e.max_point_relative, 1e-5);
  EXPECT_NEAR(sfm.p_lc[kWindowSize].norm(), 1.0, 1e-12);  // the gauge: unit baseline
  EXPECT_LT(sfm.p_lc[sfm.reference_frame].norm(), 1e-15);
}

TEST(InitialSfM, NoisyWindowMatchesTruthUpToScale) {
  SimulationOptions options;
  options.pixel_noise = 0.5;
  options.seed = 11;
  const SimulatedWindow window = simulateWindow(options);
  const SfmResult sfm = InitialSfM().reconstruct(kWindowFrames, sfmInput(window));
  ASSERT_TRUE(sfm.success) << sfm.reason;
  const SfmErrors e = compareWithTruth(window, sfm);
  std::printf("  figure: reprojection RMS before / after BA = %.3f / %.3f px (threshold 0.7 px)\n",
              sfm.initial_rms_px, sfm.final_rms_px);
  std::printf("  figure: outlier observations = %d of %d\n", sfm.outlier_count,
              sfm.observation_count);
  std::printf("  figure: max relative rotation error = %.3f deg (threshold 0.5 deg)\n",
              e.max_rotation_deg);
  std::printf("  figure: max position error / baseline = %.4f (threshold 0.05)\n",
              e.max_position_relative);
  EXPECT_LT(sfm.final_rms_px, 0.7);  // ~ the 0.5 px noise
  EXPECT_LE(sfm.final_rms_px, sfm.initial_rms_px);
  EXPECT_LT(e.max_rotation_deg, 0.5);
  EXPECT_LT(e.max_position_relative, 0.05);
}

TEST(InitialSfM, RefusesWindowsWithoutParallaxOrFeatures) {
  const SimulatedWindow still = simulateWindow(SimulationOptions::stationary());
  const SfmResult no_motion = InitialSfM().reconstruct(kWindowFrames, sfmInput(still));
  std::printf("  figure: stationary window refused = %d (%s)\n", !no_motion.success,
              no_motion.reason.substr(0, 80).c_str());
  EXPECT_FALSE(no_motion.success);
  EXPECT_NE(no_motion.reason.find("parallax"), std::string::npos) << no_motion.reason;

  SimulationOptions sparse;
  sparse.landmarks_per_frame = 2;
  const SimulatedWindow few = simulateWindow(sparse);
  const SfmResult few_features = InitialSfM().reconstruct(kWindowFrames, sfmInput(few));
  std::printf("  figure: sparse window refused = %d (%s)\n", !few_features.success,
              few_features.reason.substr(0, 80).c_str());
  EXPECT_FALSE(few_features.success);
  EXPECT_NE(few_features.reason.find("correspondences"), std::string::npos);

  EXPECT_FALSE(InitialSfM().reconstruct(2, {}).success);
  EXPECT_FALSE(InitialSfM().reconstruct(kWindowFrames, {}).success);
  SfmOptions bad;
  bad.min_pnp_points = 2;
  EXPECT_THROW(InitialSfM{bad}, std::invalid_argument);
}

TEST(InitialSfM, PnpFailsCleanlyWithTooFewPoints) {
  const std::vector<Eigen::Vector3d> points{{0, 0, 5}, {1, 0, 5}, {0, 1, 5}};
  const std::vector<Eigen::Vector2d> observations{{0, 0}, {0.2, 0}, {0, 0.2}};
  const PnpResult pnp = solvePnpFromGuess(points, observations, Eigen::Matrix3d::Identity(),
                                          Eigen::Vector3d::Zero(), 10);
  EXPECT_FALSE(pnp.success);
  EXPECT_NE(pnp.reason.find("only 3"), std::string::npos) << pnp.reason;
  EXPECT_FALSE(solvePnpFromGuess(points, {}, Eigen::Matrix3d::Identity(),
                                 Eigen::Vector3d::Zero(), 3).success);
}

TEST(InitialSfM, RansacPnpRecoversAPoseThatMistracksPullAway) {
  // 32 points 3-8 m ahead, 0.5 px of noise, 8 of them mistracked by 30-60 px; the guess is a
  // neighbour frame's pose (0.1 m and 3 deg away), as the SfM chains its PnPs.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> lateral(-2.0, 2.0), depth(3.0, 8.0), sign(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.5 / 460.0);
  const Eigen::Matrix3d R_lc =
      Eigen::AngleAxisd(0.2, Eigen::Vector3d(0.3, 1.0, 0.1).normalized()).toRotationMatrix();
  const Eigen::Vector3d p_lc(0.4, -0.1, 0.2);
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector2d> observations;
  for (int i = 0; i < 32; ++i) {
    const Eigen::Vector3d X_c(lateral(rng), lateral(rng), depth(rng));
    points.push_back(R_lc * X_c + p_lc);
    Eigen::Vector2d uv = X_c.head<2>() / X_c.z() + Eigen::Vector2d(noise(rng), noise(rng));
    if (i % 4 == 0) uv += Eigen::Vector2d(sign(rng), sign(rng)).normalized() * (30.0 + i) / 460.0;
    observations.push_back(uv);
  }
  const Eigen::Matrix3d R_guess =
      R_lc * Eigen::AngleAxisd(3.0 * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d p_guess = p_lc + Eigen::Vector3d(0.1, 0.0, 0.0);

  const PnpResult plain = solvePnpFromGuess(points, observations, R_guess, p_guess, 10);
  ASSERT_TRUE(plain.success) << plain.reason;
  const PnpResult robust =
      solvePnpRansacFromGuess(points, observations, R_guess, p_guess, 10, 3.0 / 460.0);
  ASSERT_TRUE(robust.success) << robust.reason;
  std::printf("  figure: plain PnP RMS %.1f px, %.2f deg / %.3f m off; RANSAC %d inliers, RMS %.2f "
              "px, %.3f deg / %.4f m off\n",
              plain.rms * 460.0, rotationErrorDeg(plain.R_lc, R_lc), (plain.p_lc - p_lc).norm(),
              robust.inliers, robust.rms * 460.0, rotationErrorDeg(robust.R_lc, R_lc),
              (robust.p_lc - p_lc).norm());
  EXPECT_GT(plain.rms * 460.0, 5.0);  // the SfM's threshold refuses the plain PnP
  EXPECT_EQ(robust.inliers, 24);
  EXPECT_LT(robust.rms * 460.0, 1.0);
  EXPECT_LT(rotationErrorDeg(robust.R_lc, R_lc), 0.2);
  EXPECT_LT((robust.p_lc - p_lc).norm(), 0.01);
  EXPECT_FALSE(solvePnpRansacFromGuess(points, observations, R_guess, p_guess, 25, 3.0 / 460.0)
                   .success);
}

TEST(RelativePose, FivePointRecoversRotationAndDirection) {
  const SimulatedWindow window = simulateWindow(SimulationOptions());
  const int a = 0, b = kWindowSize;
  const RelativePoseResult pose = estimateRelativePose(window.correspondences(a, b));
  ASSERT_TRUE(pose.success) << pose.reason;
  const CameraPose ca = window.camera(a), cb = window.camera(b);
  const Eigen::Matrix3d R_true = cb.R_wc.transpose() * ca.R_wc;  // X_b = R X_a + t
  const Eigen::Vector3d t_true = (cb.R_wc.transpose() * (ca.p_wc - cb.p_wc)).normalized();
  const double rotation_error = rotationErrorDeg(pose.R, R_true);
  const double direction_error = std::acos(std::min(1.0, pose.t.dot(t_true))) * 180.0 / M_PI;
  std::printf("  figure: five-point rotation error = %.2e deg, translation direction error = "
              "%.2e deg (threshold 1e-3)\n", rotation_error, direction_error);
  EXPECT_LT(rotation_error, 1e-3);
  EXPECT_LT(direction_error, 1e-3);
  EXPECT_EQ(pose.inlier_count, static_cast<int>(window.correspondences(a, b).size()));
  EXPECT_FALSE(estimateRelativePose({}).success);
}

TEST(SfmReprojectionCost, AnalyticJacobiansMatchNumeric) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const QuaternionRightManifold manifold;
  double max_error = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::Quaterniond q(Eigen::AngleAxisd(u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized()));
    Eigen::Vector3d p(u(rng), u(rng), u(rng));
    Eigen::Vector3d X = p + q * Eigen::Vector3d(u(rng), u(rng), 4.0 + u(rng));
    const SfmReprojectionCost cost(Eigen::Vector2d(u(rng), u(rng)) * 0.3);
    const double* params[3] = {q.coeffs().data(), p.data(), X.data()};
    Eigen::Vector2d r;
    Eigen::Matrix<double, 2, 4, Eigen::RowMajor> Jq;
    Eigen::Matrix<double, 2, 3, Eigen::RowMajor> Jp, JX;
    double* jacobians[3] = {Jq.data(), Jp.data(), JX.data()};
    ASSERT_TRUE(cost.Evaluate(params, r.data(), jacobians));
    EXPECT_EQ(Jq.col(3).norm(), 0.0);

    const double h = 1e-6;
    Eigen::Matrix<double, 2, 9> numeric;
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d d = h * Eigen::Vector3d::Unit(i);
      Eigen::Quaterniond q_plus, q_minus;
      const Eigen::Vector3d minus_d = -d;
      manifold.Plus(q.coeffs().data(), d.data(), q_plus.coeffs().data());
      manifold.Plus(q.coeffs().data(), minus_d.data(), q_minus.coeffs().data());
      Eigen::Vector2d r_plus, r_minus;
      const double* pp[3] = {q_plus.coeffs().data(), p.data(), X.data()};
      const double* pm[3] = {q_minus.coeffs().data(), p.data(), X.data()};
      cost.Evaluate(pp, r_plus.data(), nullptr);
      cost.Evaluate(pm, r_minus.data(), nullptr);
      numeric.col(i) = (r_plus - r_minus) / (2 * h);
      for (int block = 1; block <= 2; ++block) {
        Eigen::Vector3d v_plus = block == 1 ? p : X, v_minus = v_plus;
        v_plus += d;
        v_minus -= d;
        const double* qp[3] = {q.coeffs().data(), block == 1 ? v_plus.data() : p.data(),
                               block == 2 ? v_plus.data() : X.data()};
        const double* qm[3] = {q.coeffs().data(), block == 1 ? v_minus.data() : p.data(),
                               block == 2 ? v_minus.data() : X.data()};
        cost.Evaluate(qp, r_plus.data(), nullptr);
        cost.Evaluate(qm, r_minus.data(), nullptr);
        numeric.col(3 * block + i) = (r_plus - r_minus) / (2 * h);
      }
    }
    Eigen::Matrix<double, 2, 9> analytic;
    analytic << Jq.leftCols<3>(), Jp, JX;
    max_error = std::max(max_error, (analytic - numeric).cwiseAbs().maxCoeff() /
                                        std::max(1.0, analytic.cwiseAbs().maxCoeff()));
  }
  std::printf("  figure: max Jacobian error (analytic vs numeric, relative) = %.2e "
              "(threshold 1e-6)\n", max_error);
  EXPECT_LT(max_error, 1e-6);

  // Manifold: Minus inverts Plus.
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  const Eigen::Vector3d delta(0.1, -0.2, 0.3);
  Eigen::Quaterniond moved;
  Eigen::Vector3d recovered;
  manifold.Plus(q.coeffs().data(), delta.data(), moved.coeffs().data());
  manifold.Minus(moved.coeffs().data(), q.coeffs().data(), recovered.data());
  EXPECT_LT((recovered - delta).norm(), 1e-12);

  // A point on the camera plane is refused rather than dividing by zero.
  const Eigen::Quaterniond identity = Eigen::Quaterniond::Identity();
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero(), on_plane(1.0, 0.0, 0.0);
  const double* degenerate[3] = {identity.coeffs().data(), zero.data(), on_plane.data()};
  Eigen::Vector2d r;
  EXPECT_FALSE(SfmReprojectionCost(Eigen::Vector2d::Zero()).Evaluate(degenerate, r.data(), nullptr));
}

}  // namespace
}  // namespace vins_estimator
