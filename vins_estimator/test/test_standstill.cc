// Rest detection (initial/standstill.h) and the factors of a platform at rest
// (factor/standstill_factor.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include <Eigen/Geometry>

#include "numeric_jacobian.h"
#include "random_state.h"
#include "vins_estimator/factor/standstill_factor.h"
#include "vins_estimator/initial/standstill.h"

namespace vins_estimator {
namespace {

constexpr double kFrameInterval = 0.1;
constexpr int kSamplesPerFrame = 20;

// IMU samples over one frame interval ending at t_end: a constant specific force and rate plus
// white noise (the first sample at the previous frame's time, as the estimator hands them).
std::vector<ImuSample> interval(double t_end, const Eigen::Vector3d& acc, const Eigen::Vector3d& gyr,
                                double acc_noise, std::mt19937& rng) {
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<ImuSample> samples;
  for (int k = 0; k <= kSamplesPerFrame; ++k) {
    ImuSample s;
    s.t = t_end - kFrameInterval + k * kFrameInterval / kSamplesPerFrame;
    s.acc = acc + acc_noise * Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    s.gyr = gyr;
    samples.push_back(s);
  }
  return samples;
}

std::vector<FeaturePoint> grid(const Eigen::Vector2d& shift, int count = 60) {
  std::vector<FeaturePoint> points;
  for (int i = 0; i < count; ++i) {
    FeaturePoint p;
    p.id = i;
    p.pixel = Eigen::Vector2d(20.0 * (i % 10), 30.0 * (i / 10)) + shift;
    points.push_back(p);
  }
  return points;
}

const Eigen::Vector3d kUp(0.3, -0.2, 9.8);
const Eigen::Vector3d kGyroBias(0.01, -0.02, 0.005);

TEST(StandstillDetector, RestIsDeclaredAfterTheMinimumDurationWithTheMeans) {
  std::mt19937 rng(1);
  StandstillDetector detector;
  detector.addFrame(0.0, {}, grid(Eigen::Vector2d::Zero()));
  EXPECT_FALSE(detector.atRest());
  int frames_until_rest = 0;
  for (int k = 1; k <= 10; ++k) {
    // Vibration far above the sensor noise (0.4 m/s^2 per axis and sample): the means agree.
    detector.addFrame(k * kFrameInterval, interval(k * kFrameInterval, kUp, kGyroBias, 0.4, rng),
                      grid(Eigen::Vector2d(0.2 * (k % 2), 0.0)));
    if (detector.atRest() && frames_until_rest == 0) frames_until_rest = k;
  }
  std::printf("  figure: frames until rest = %d (expected 3: min_duration 0.3 s), mean specific "
              "force error %.3f m/s^2 (threshold 0.1)\n",
              frames_until_rest, (detector.meanAccel() - kUp).norm());
  EXPECT_EQ(frames_until_rest, 3);  // min_duration 0.3 s
  ASSERT_TRUE(detector.atRest());
  EXPECT_NEAR(detector.restDuration(), 1.0, 1e-9);
  EXPECT_NEAR(detector.restStartTime(), 0.0, 1e-9);
  EXPECT_LT((detector.meanAccel() - kUp).norm(), 0.1);
  EXPECT_LT((detector.meanGyro() - kGyroBias).norm(), 1e-9);
}

TEST(StandstillDetector, FeatureMotionEndsTheRest) {
  std::mt19937 rng(2);
  StandstillDetector detector;
  detector.addFrame(0.0, {}, grid(Eigen::Vector2d::Zero()));
  for (int k = 1; k <= 5; ++k) {
    detector.addFrame(k * kFrameInterval, interval(k * kFrameInterval, kUp, kGyroBias, 0.05, rng),
                      grid(Eigen::Vector2d::Zero()));
  }
  ASSERT_TRUE(detector.atRest());
  // A slow, steady translation the IMU cannot see: 0.4 px per frame, 2 px after 5 frames.
  bool ended = false;
  for (int k = 6; k <= 10 && !ended; ++k) {
    detector.addFrame(k * kFrameInterval, interval(k * kFrameInterval, kUp, kGyroBias, 0.05, rng),
                      grid(Eigen::Vector2d(0.4 * (k - 5), 0.0)));
    ended = !detector.atRest();
  }
  std::printf("  figure: rest ended by a 0.4 px/frame drift = %d (expected 1): %s\n", ended,
              detector.reason().c_str());
  EXPECT_TRUE(ended);
  EXPECT_NE(detector.reason().find("features moved"), std::string::npos) << detector.reason();
}

TEST(StandstillDetector, ImuChangeOrMissingViewEndsTheRest) {
  for (int variant = 0; variant < 3; ++variant) {
    std::mt19937 rng(3);
    StandstillDetector detector;
    detector.addFrame(0.0, {}, grid(Eigen::Vector2d::Zero()));
    for (int k = 1; k <= 5; ++k) {
      detector.addFrame(k * kFrameInterval,
                        interval(k * kFrameInterval, kUp, kGyroBias, 0.05, rng),
                        grid(Eigen::Vector2d::Zero()));
    }
    ASSERT_TRUE(detector.atRest());
    const double t = 6 * kFrameInterval;
    if (variant == 0) {  // pushed: the mean specific force changes by 1 m/s^2
      detector.addFrame(t, interval(t, kUp + Eigen::Vector3d(1.0, 0.0, 0.0), kGyroBias, 0.05, rng),
                        grid(Eigen::Vector2d::Zero()));
      EXPECT_NE(detector.reason().find("specific force"), std::string::npos);
    } else if (variant == 1) {  // turning at 0.1 rad/s in a textureless direction
      detector.addFrame(t, interval(t, kUp, kGyroBias + Eigen::Vector3d(0.0, 0.0, 0.1), 0.05, rng),
                        grid(Eigen::Vector2d::Zero()));
      EXPECT_NE(detector.reason().find("rate"), std::string::npos);
    } else {  // a black image: nothing to confirm the rest with
      detector.addFrame(t, interval(t, kUp, kGyroBias, 0.05, rng), grid(Eigen::Vector2d::Zero(), 5));
      EXPECT_NE(detector.reason().find("features tracked"), std::string::npos);
    }
    std::printf("  figure: variant %d ends the rest = %d (expected 1): %s\n", variant,
                !detector.atRest(), detector.reason().c_str());
    EXPECT_FALSE(detector.atRest()) << "variant " << variant;
  }
}

// A hand-held sensor sways (here 2 cm and 0.4 deg at 0.5-1 Hz, the image moving by the rotation's
// 3 px plus the translation's at 2 m): at each turning point the velocity is zero for a moment
// but the acceleration is not (0.2-0.8 m/s^2 sideways, i.e. 1-5 deg of false tilt). The
// detector must not call any of it rest. (A sway of half that or less can pass at its turning
// points, as the image then moves < 1 px in 0.3 s; its false tilt, <= 0.6 deg, is what the
// accelerometer-bias prior allows at any start at rest.)
TEST(StandstillDetector, AHandHeldSwayIsNeverRest) {
  constexpr double kFocal = 460.0, kDepth = 2.0, kGravity = 9.81;
  for (const double hz : {0.5, 0.7, 1.0}) {
    const double w = 2.0 * M_PI * hz;
    const double sway_m = 0.02, sway_rad = 0.4 * M_PI / 180.0;
    StandstillDetector detector;
    int frames_at_rest = 0, frames = 0;
    std::string last_reason;
    detector.addFrame(0.0, {}, grid(Eigen::Vector2d::Zero()));
    for (int k = 1; k <= 60; ++k) {  // 6 s
      const double t_end = k * kFrameInterval;
      std::vector<ImuSample> imu;
      for (int j = 0; j <= kSamplesPerFrame; ++j) {
        ImuSample s;
        s.t = t_end - kFrameInterval + j * kFrameInterval / kSamplesPerFrame;
        const double phase = w * s.t;
        // Sideways (x) sway and a roll about the viewing direction's y axis, in step.
        const double accel_x = -sway_m * w * w * std::sin(phase);
        const double roll = sway_rad * std::sin(phase);
        s.acc = Eigen::Vector3d(accel_x + kGravity * std::sin(roll), 0.0,
                                kGravity * std::cos(roll));
        s.gyr = kGyroBias + Eigen::Vector3d(0.0, sway_rad * w * std::cos(phase), 0.0);
        imu.push_back(s);
      }
      const double shift_px = kFocal * (sway_rad + sway_m / kDepth) * std::sin(w * t_end);
      detector.addFrame(t_end, imu, grid(Eigen::Vector2d(shift_px, 0.0)));
      ++frames;
      if (detector.atRest()) ++frames_at_rest;
      else last_reason = detector.reason();
    }
    std::printf("  figure: %.1f Hz sway: frames called rest = %d of %d (threshold 0); last "
                "reason: %s\n", hz, frames_at_rest, frames, last_reason.c_str());
    EXPECT_EQ(frames_at_rest, 0) << hz << " Hz";
  }
}

TEST(StandstillOptions, RejectsBadThresholds) {
  StandstillOptions options;
  options.max_feature_motion_px = 0.0;
  EXPECT_THROW(StandstillDetector{options}, std::invalid_argument);
  EXPECT_THROW(ZeroVelocityFactor(0.0), std::invalid_argument);
  EXPECT_THROW(ZeroMotionFactor(1e-3, -1.0), std::invalid_argument);
}

TEST(StandstillFactors, AnalyticJacobiansMatchNumeric) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst_motion_error = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    double pose_i[kPoseSize], pose_j[kPoseSize], speed_bias[kSpeedBiasSize];
    const Eigen::Quaterniond q_i =
        Eigen::Quaterniond(Eigen::AngleAxisd(3.0 * u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized()));
    // Near rest (the use) and far from it (the formula must hold anyway).
    const double angle = trial < 10 ? 1e-3 * u(rng) : 0.5 * u(rng);
    const Eigen::Quaterniond q_j =
        q_i * Eigen::Quaterniond(Eigen::AngleAxisd(angle, Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized()));
    testing_support::writePose(Eigen::Vector3d(u(rng), u(rng), u(rng)), q_i, pose_i);
    testing_support::writePose(Eigen::Vector3d(u(rng), u(rng), u(rng)), q_j, pose_j);
    for (double& x : speed_bias) x = u(rng);

    const ZeroMotionFactor motion(2e-3, 1e-3);
    const std::vector<double*> motion_blocks = {pose_i, pose_j};
    const double motion_error = testing_support::maxRelativeJacobianError(
        testing_support::analyticTangentJacobians(motion, motion_blocks),
        testing_support::numericTangentJacobians(motion, motion_blocks));
    worst_motion_error = std::max(worst_motion_error, motion_error);
    EXPECT_LT(motion_error, 1e-6) << "trial " << trial;

    const ZeroVelocityFactor velocity(0.01);
    const std::vector<double*> velocity_blocks = {speed_bias};
    EXPECT_LT(testing_support::maxRelativeJacobianError(
                  testing_support::analyticTangentJacobians(velocity, velocity_blocks),
                  testing_support::numericTangentJacobians(velocity, velocity_blocks)),
              1e-6);
    Eigen::Vector3d r;
    const double* velocity_params[] = {speed_bias};
    velocity.Evaluate(velocity_params, r.data(), nullptr);
    EXPECT_LT((r - Eigen::Map<const Eigen::Vector3d>(speed_bias) / 0.01).norm(), 1e-12);
  }
  std::printf("  figure: zero-motion Jacobian, worst relative error vs numeric = %.1e "
              "(threshold 1e-6)\n", worst_motion_error);
}

}  // namespace
}  // namespace vins_estimator
