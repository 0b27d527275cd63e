// Visual-inertial alignment on simulated windows: SfM (five-point + PnP + BA) on noisy
// observations, then gyro bias, velocities, gravity and scale from noisy, biased IMU data, and
// the move into the gravity-aligned world. Degenerate windows must be refused with a reason.
#include "simulated_window.h"
#include "vins_estimator/feature_manager.h"
#include "vins_estimator/initial/gravity_aligned_world.h"
#include "vins_estimator/initial/initial_sfm.h"
#include "vins_estimator/initial/visual_inertial_alignment.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace vins_estimator {
namespace {

using testing::SimulatedWindow;
using testing::SimulationOptions;
using testing::rotationErrorDeg;
using testing::simulateWindow;

// EuRoC V1_01_easy ground-truth biases at the start of the sequence (euroc_gt/V1_01_easy.csv).
const Eigen::Vector3d kGyroBias(-0.00224703, 0.0215352, 0.0770299);
const Eigen::Vector3d kAccBias(-0.0180115, 0.0659796, 0.0309774);

SimulationOptions realisticWindow(unsigned seed) {
  SimulationOptions o;
  o.pixel_noise = 0.5;
  o.gyr_noise = 2.4e-3;  // ADIS16448: 1.7e-4 rad/s/sqrt(Hz) and 2.0e-3 m/s^2/sqrt(Hz) at 200 Hz
  o.acc_noise = 2.8e-2;
  o.gyr_bias = kGyroBias;
  o.acc_bias = kAccBias;
  o.seed = seed;
  return o;
}

double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

// SfM of a simulated window and the alignment input built from it, as the estimator does.
struct Pipeline {
  SimulatedWindow window;
  SfmResult sfm;
  std::vector<AlignmentFrame> frames;
  FeatureManager features;

  explicit Pipeline(const SimulationOptions& options) : window(simulateWindow(options)) {
    for (int k = 0; k < options.num_frames; ++k) {
      features.addFeaturesCheckParallax(k, window.frames[k].features, 0.0);
    }
    sfm = InitialSfM().reconstruct(options.num_frames, sfmFeaturesFrom(features));
    if (!sfm.success) return;
    for (int k = 0; k < options.num_frames; ++k) {
      AlignmentFrame f;
      f.R_c0_b = sfm.R_lc[k] * window.R_bc.transpose();
      f.p_c0_c = sfm.p_lc[k];
      f.preintegration = window.preintegrations[k].get();
      frames.push_back(f);
    }
  }

  // The truth in the SfM frame c0 = camera of the reference frame.
  const CameraPose reference() const { return window.camera(sfm.reference_frame); }
  double trueScale() const {
    const CameraPose ref = reference();
    const CameraPose newest = window.camera(window.options.num_frames - 1);
    return (newest.p_wc - ref.p_wc).norm() / sfm.p_lc.back().norm();
  }
  Eigen::Vector3d trueGravityC0() const { return reference().R_wc.transpose() * window.gravity(); }
};

struct AlignmentErrors {
  double scale_relative = 0.0;
  double gravity_deg = 0.0;
  double gyro_bias = 0.0;       // rad/s
  double max_velocity = 0.0;    // m/s
};

AlignmentErrors errorsOf(const Pipeline& p, const AlignmentResult& a) {
  AlignmentErrors e;
  e.scale_relative = std::abs(a.scale - p.trueScale()) / p.trueScale();
  e.gravity_deg = angleDeg(a.gravity_c0, p.trueGravityC0());
  e.gyro_bias = (a.gyro_bias - p.window.options.gyr_bias).norm();
  for (size_t k = 0; k < p.frames.size(); ++k) {
    const Eigen::Vector3d v_true = p.window.frames[k].R_wb.transpose() * p.window.frames[k].v_wb;
    e.max_velocity = std::max(e.max_velocity, (a.velocities_body[k] - v_true).norm());
  }
  return e;
}

TEST(VisualInertialAlignment, NoiseFreeWindowIsAlignedExactly) {
  SimulationOptions options;
  options.gyr_bias = kGyroBias;  // a gyro bias, but no noise and no accelerometer bias
  Pipeline p(options);
  ASSERT_TRUE(p.sfm.success) << p.sfm.reason;
  const AlignmentResult a = alignVisualInertial(p.frames, p.window.t_bc, AlignmentOptions{9.81});
  ASSERT_TRUE(a.success) << a.reason;
  const AlignmentErrors e = errorsOf(p, a);
  std::printf("  figure: noise-free scale error = %.2e (threshold 1e-3)\n", e.scale_relative);
  std::printf("  figure: noise-free gravity direction error = %.2e deg (threshold 0.05)\n",
              e.gravity_deg);
  std::printf("  figure: noise-free gyro bias error = %.2e rad/s (threshold 1e-4)\n", e.gyro_bias);
  std::printf("  figure: noise-free max velocity error = %.2e m/s (threshold 5e-3)\n",
              e.max_velocity);
  // What remains is the mid-point integration error of the 200 Hz preintegration.
  EXPECT_LT(e.scale_relative, 1e-3);
  EXPECT_LT(e.gravity_deg, 0.05);
  EXPECT_LT(e.gyro_bias, 1e-4);
  EXPECT_LT(e.max_velocity, 5e-3);
  EXPECT_NEAR(a.gravity_c0.norm(), 9.81, 1e-9);
}

TEST(VisualInertialAlignment, NoisyBiasedWindowRecoversScaleGravityAndGyroBias) {
  double worst_scale = 0.0, worst_gravity = 0.0, worst_bias = 0.0, worst_velocity = 0.0;
  for (unsigned seed : {21u, 22u, 23u}) {
    Pipeline p(realisticWindow(seed));
    ASSERT_TRUE(p.sfm.success) << p.sfm.reason;
    const AlignmentResult a = alignVisualInertial(p.frames, p.window.t_bc, AlignmentOptions{9.81});
    ASSERT_TRUE(a.success) << "seed " << seed << ": " << a.reason;
    const AlignmentErrors e = errorsOf(p, a);
    std::printf("  seed %u: SfM RMS %.2f px, linear |g| = %.3f, scale %.4f (true %.4f), "
                "scale std %.4f\n", seed, p.sfm.final_rms_px, a.linear_gravity_norm, a.scale,
                p.trueScale(), a.scale_relative_std);
    worst_scale = std::max(worst_scale, e.scale_relative);
    worst_gravity = std::max(worst_gravity, e.gravity_deg);
    worst_bias = std::max(worst_bias, e.gyro_bias);
    worst_velocity = std::max(worst_velocity, e.max_velocity);
  }
  std::printf("  figure: max scale error = %.2f %% (threshold 2 %%)\n", 100 * worst_scale);
  std::printf("  figure: max gravity direction error = %.3f deg (threshold 1 deg)\n",
              worst_gravity);
  std::printf("  figure: max gyro bias error = %.4f rad/s = %.1f %% of |bg| (threshold 10 %%)\n",
              worst_bias, 100 * worst_bias / kGyroBias.norm());
  std::printf("  figure: max velocity error = %.3f m/s (threshold 0.1)\n", worst_velocity);
  EXPECT_LT(worst_scale, 0.02);
  EXPECT_LT(worst_gravity, 1.0);
  EXPECT_LT(worst_bias, 0.1 * kGyroBias.norm());
  EXPECT_LT(worst_velocity, 0.1);
}

TEST(VisualInertialAlignment, WorldWindowMatchesTheTruth) {
  Pipeline p(realisticWindow(31));
  ASSERT_TRUE(p.sfm.success) << p.sfm.reason;
  const AlignmentResult a = alignVisualInertial(p.frames, p.window.t_bc, AlignmentOptions{9.81});
  ASSERT_TRUE(a.success) << a.reason;
  p.features.triangulate([&] {
    std::vector<CameraPose> cameras;
    for (size_t k = 0; k < p.sfm.R_lc.size(); ++k) cameras.push_back({p.sfm.R_lc[k], p.sfm.p_lc[k]});
    return cameras;
  }());
  const WorldWindow world = alignWindowToWorld(p.frames, a, p.window.t_bc, &p.features);

  // The truth in the estimate's gauge: first body at the origin, and the world yaw that best
  // maps the first true attitude onto the estimated one. (The estimate zeroes the z-y-x yaw of
  // the first body, which is ill-conditioned here: the EuRoC IMU x axis points up, pitch ~ 90°.)
  const auto& truth = p.window.frames;
  const Eigen::Matrix3d R_gauge =
      Eigen::AngleAxisd(yawOf(world.R_wb[0] * truth[0].R_wb.transpose()), Eigen::Vector3d::UnitZ())
          .toRotationMatrix();
  double max_position = 0.0, max_rotation = 0.0, max_velocity = 0.0;
  for (size_t k = 0; k < truth.size(); ++k) {
    max_position = std::max(max_position,
                            (world.p_wb[k] - R_gauge * (truth[k].p_wb - truth[0].p_wb)).norm());
    max_rotation = std::max(max_rotation, rotationErrorDeg(world.R_wb[k], R_gauge * truth[k].R_wb));
    max_velocity = std::max(max_velocity, (world.v_wb[k] - R_gauge * truth[k].v_wb).norm());
  }
  std::vector<double> depth_errors;
  for (const FeatureTrack& track : p.features.tracks()) {
    if (track.depth_status != DepthStatus::kOk) continue;
    const double d = p.window.trueDepth(track.id, track.start_frame);
    depth_errors.push_back(std::abs(track.depth - d) / d);
  }
  ASSERT_GT(depth_errors.size(), 100u);
  std::sort(depth_errors.begin(), depth_errors.end());
  const double median_depth_relative = depth_errors[depth_errors.size() / 2];
  std::printf("  figure: world position error = %.3f m over a %.2f m window (threshold 0.03)\n",
              max_position, (truth.back().p_wb - truth.front().p_wb).norm());
  std::printf("  figure: world rotation error = %.3f deg (threshold 1 deg)\n", max_rotation);
  std::printf("  figure: world velocity error = %.3f m/s (threshold 0.1)\n", max_velocity);
  std::printf("  figure: metric depth error median = %.2f %% (threshold 3 %%), max = %.1f %%\n",
              100 * median_depth_relative, 100 * depth_errors.back());
  EXPECT_LT(max_position, 0.03);
  EXPECT_LT(max_rotation, 1.0);
  EXPECT_LT(max_velocity, 0.1);
  EXPECT_LT(median_depth_relative, 0.03);
  EXPECT_LT((world.gravity_w - Eigen::Vector3d(0, 0, 9.81)).norm(), 1e-9);
  EXPECT_LT(world.p_wb[0].norm(), 1e-12);
  EXPECT_LT(std::abs(yawOf(world.R_wb[0])), 1e-12);
}

TEST(VisualInertialAlignment, RefusesUnobservableScaleAndInconsistentImu) {
  // Constant velocity (rotation only excites the gyro): the scale is not observable.
  SimulationOptions constant_velocity = realisticWindow(41);
  constant_velocity.translation_amplitude.setZero();
  constant_velocity.drift_velocity = Eigen::Vector3d(0.2, 0.8, 0.3);
  Pipeline cv(constant_velocity);
  ASSERT_TRUE(cv.sfm.success) << cv.sfm.reason;
  const AlignmentResult no_acceleration =
      alignVisualInertial(cv.frames, cv.window.t_bc, AlignmentOptions{9.81});
  std::printf("  figure: constant-velocity window refused = %d (%s)\n", !no_acceleration.success,
              no_acceleration.reason.c_str());
  EXPECT_FALSE(no_acceleration.success);
  EXPECT_FALSE(no_acceleration.reason.empty());

  // IMU data of another motion: gravity cannot come out with the right magnitude.
  Pipeline p(realisticWindow(42));
  ASSERT_TRUE(p.sfm.success) << p.sfm.reason;
  SimulationOptions other = realisticWindow(43);
  other.translation_amplitude *= 3.0;
  other.translation_frequency = Eigen::Vector3d(1.3, 1.1, 0.9);
  const SimulatedWindow other_imu = simulateWindow(other);
  for (size_t k = 1; k < p.frames.size(); ++k) p.frames[k].preintegration = other_imu.preintegrations[k].get();
  const AlignmentResult inconsistent = alignVisualInertial(p.frames, p.window.t_bc, AlignmentOptions{9.81});
  std::printf("  figure: inconsistent-IMU window refused = %d (%s)\n", !inconsistent.success,
              inconsistent.reason.c_str());
  EXPECT_FALSE(inconsistent.success);
  EXPECT_FALSE(inconsistent.reason.empty());

  // Too few frames; missing preintegration; bad options.
  std::vector<AlignmentFrame> three(p.frames.begin(), p.frames.begin() + 3);
  EXPECT_FALSE(alignVisualInertial(three, p.window.t_bc).success);
  std::vector<AlignmentFrame> broken = p.frames;
  broken[4].preintegration = nullptr;
  EXPECT_THROW(alignVisualInertial(broken, p.window.t_bc), std::invalid_argument);
  AlignmentOptions bad;
  bad.g_norm = -1.0;
  EXPECT_THROW(alignVisualInertial(p.frames, p.window.t_bc, bad), std::invalid_argument);
  EXPECT_THROW(alignWindowToWorld(p.frames, inconsistent, p.window.t_bc), std::invalid_argument);
}

TEST(VisualInertialAlignment, GyroBiasFromTrueRotationsAndRepropagation) {
  SimulationOptions options;
  options.gyr_bias = kGyroBias;
  const SimulatedWindow window = simulateWindow(options);
  std::vector<AlignmentFrame> frames(window.frames.size());
  for (size_t k = 0; k < frames.size(); ++k) {
    frames[k].R_c0_b = window.frames[k].R_wb;
    frames[k].preintegration = window.preintegrations[k].get();
  }
  const Eigen::Vector3d bias = solveGyroscopeBias(frames);
  double max_rotation_error = 0.0;
  for (size_t k = 1; k < frames.size(); ++k) {
    EXPECT_EQ(frames[k].preintegration->linearizedBg(), bias);
    const Eigen::Matrix3d visual = window.frames[k - 1].R_wb.transpose() * window.frames[k].R_wb;
    max_rotation_error = std::max(
        max_rotation_error,
        rotationErrorDeg(frames[k].preintegration->deltaQ().toRotationMatrix(), visual));
  }
  std::printf("  figure: gyro bias error = %.2e rad/s (threshold 1e-5)\n", (bias - kGyroBias).norm());
  std::printf("  figure: repropagated rotation error = %.2e deg (threshold 1e-3)\n",
              max_rotation_error);
  EXPECT_LT((bias - kGyroBias).norm(), 1e-5);
  EXPECT_LT(max_rotation_error, 1e-3);
}

// The acceptance checks as a whole: a window with enough motion is accepted within a few percent
// of scale and a degree of gravity; a window whose camera only rotates (no translation to
// triangulate from, however large the image motion) and one whose IMU runs a frame off the
// camera are refused, whatever step refuses them.
TEST(VisualInertialAlignment, AcceptsAGoodWindowAndRefusesWrongOnes) {
  Pipeline good(realisticWindow(51));
  ASSERT_TRUE(good.sfm.success) << good.sfm.reason;
  const AlignmentResult accepted = alignVisualInertial(good.frames, good.window.t_bc, AlignmentOptions{9.81});
  const AlignmentErrors e = errorsOf(good, accepted);
  std::printf("  figure: good window accepted = %d, scale error %.2f %% (threshold 3 %%), gravity "
              "error %.3f deg (threshold 1 deg), residual RMS %.2f (max %.1f), gravity std %.3f "
              "deg, scale std %.4f\n",
              accepted.success, 100 * e.scale_relative, e.gravity_deg, accepted.residual_rms,
              AlignmentOptions().max_residual_rms, accepted.gravity_std_deg,
              accepted.scale_relative_std);
  EXPECT_TRUE(accepted.success) << accepted.reason;
  EXPECT_LT(e.scale_relative, 0.03);
  EXPECT_LT(e.gravity_deg, 1.0);

  SimulationOptions rotation_only = realisticWindow(52);
  rotation_only.translation_amplitude.setZero();
  rotation_only.drift_velocity.setZero();
  rotation_only.rotation_amplitude_deg = 15.0;
  Pipeline rotating(rotation_only);
  std::string reason = rotating.sfm.success ? "" : "vision-only SfM: " + rotating.sfm.reason;
  if (rotating.sfm.success) {
    const AlignmentResult a = alignVisualInertial(rotating.frames, rotating.window.t_bc, AlignmentOptions{9.81});
    EXPECT_FALSE(a.success) << "scale " << a.scale << ", scale std " << a.scale_relative_std;
    reason = a.success ? "" : "alignment: " + a.reason;
  }
  std::printf("  figure: rotation-only window refused = %d (%s)\n", !reason.empty(),
              reason.substr(0, 160).c_str());

  // An IMU 100 ms (one frame) ahead of the camera: every interval pairs the camera's motion with
  // the IMU of the next one.
  SimulatedWindow imu_of_good = simulateWindow(realisticWindow(51));
  std::vector<AlignmentFrame> lagged(good.frames.begin(), good.frames.end() - 1);
  for (size_t k = 1; k < lagged.size(); ++k) {
    lagged[k].preintegration = imu_of_good.preintegrations[k + 1].get();
  }
  const AlignmentResult inconsistent = alignVisualInertial(lagged, good.window.t_bc, AlignmentOptions{9.81});
  std::printf("  figure: IMU 100 ms off the camera refused = %d (%s), residual RMS %.2f\n",
              !inconsistent.success, inconsistent.reason.c_str(), inconsistent.residual_rms);
  EXPECT_FALSE(inconsistent.success);
}

TEST(GravityAlignedWorld, RotatesGravityToZAndZeroesTheFirstYaw) {
  const Eigen::Vector3d g_c0(1.0, -9.0, 3.0);
  const Eigen::Matrix3d R_c0_b0 =
      Eigen::AngleAxisd(0.8, Eigen::Vector3d(0.3, -1.0, 0.2).normalized()).toRotationMatrix();
  const Eigen::Matrix3d R = gravityAlignedRotation(g_c0, R_c0_b0);
  const double gravity_error = (R * g_c0 - Eigen::Vector3d(0, 0, g_c0.norm())).norm();
  std::printf("  figure: |R g - (0, 0, |g|)| = %.2e, yaw = %.2e rad (threshold 1e-12)\n",
              gravity_error, yawOf(R * R_c0_b0));
  EXPECT_LT(gravity_error, 1e-12);
  EXPECT_LT(std::abs(yawOf(R * R_c0_b0)), 1e-12);
  EXPECT_LT((R * R.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_THROW(gravityAlignedRotation(Eigen::Vector3d::Zero(), R_c0_b0), std::invalid_argument);
}

}  // namespace
}  // namespace vins_estimator
