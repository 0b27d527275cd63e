// The pose published from a start at rest until vision initializes (initial/rest_start_pose.h).
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <cstdio>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "vins_estimator/initial/gravity_aligned_world.h"
#include "vins_estimator/initial/rest_start_pose.h"
#include "vins_estimator/state_layout.h"

namespace vins_estimator {
namespace {

constexpr double kG = 9.81;
constexpr double kFrameInterval = 0.05;
constexpr int kSamplesPerFrame = 10;
const Eigen::Vector3d kGravity(0.0, 0.0, kG);

// A platform tilted by R_true that rests until `rest_end` and then accelerates at a constant
// world acceleration without rotating; its accelerometer has a constant bias.
struct Scenario {
  Eigen::Matrix3d R_true =
      (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitY()))
          .toRotationMatrix();
  Eigen::Vector3d accel_bias = Eigen::Vector3d(0.08, -0.06, 0.03);
  Eigen::Vector3d gyro_bias = Eigen::Vector3d(0.004, -0.003, 0.002);
  Eigen::Vector3d acceleration = Eigen::Vector3d(1.0, 0.5, 0.2);
  double rest_end = 1.0;
  // Settling on the ground while "at rest": a slow roll (rad/s) until rest_end.
  double settle_rate = 0.0;

  Eigen::Matrix3d attitude(double t) const {
    const double angle = settle_rate * (std::min(t, rest_end) - rest_end);
    return R_true * Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitX()).toRotationMatrix();
  }

  Eigen::Vector3d worldAcceleration(double t) const {
    return t > rest_end ? acceleration : Eigen::Vector3d::Zero();
  }
  Eigen::Vector3d position(double t) const {
    const double moving = std::max(0.0, t - rest_end);
    return 0.5 * acceleration * moving * moving;
  }
  std::vector<ImuSample> interval(double t_end) const {
    std::vector<ImuSample> samples;
    for (int k = 0; k <= kSamplesPerFrame; ++k) {
      ImuSample s;
      s.t = t_end - kFrameInterval + k * kFrameInterval / kSamplesPerFrame;
      s.acc = attitude(s.t).transpose() * (worldAcceleration(s.t) + kGravity) + accel_bias;
      s.gyr = gyro_bias + (s.t < rest_end ? settle_rate : 0.0) * Eigen::Vector3d::UnitX();
      samples.push_back(s);
    }
    return samples;
  }
  // The features the standstill detector sees: still at rest, sliding once the platform moves.
  std::vector<FeaturePoint> points(double t) const {
    std::vector<FeaturePoint> out;
    const double shift = 400.0 * position(t).norm();
    for (int i = 0; i < 60; ++i) {
      FeaturePoint p;
      p.id = i;
      p.pixel = Eigen::Vector2d(20.0 * (i % 10) + shift, 30.0 * (i / 10));
      out.push_back(p);
    }
    return out;
  }
};

struct RestRun {
  StandstillDetector standstill;
  RestStartPose rest_pose;
  double first_pose_time = -1.0;

  explicit RestRun(const RestStartPoseOptions& options = RestStartPoseOptions())
      : rest_pose(kGravity, ImuNoise(), options) {}

  void frame(const Scenario& scenario, double t) {
    const std::vector<ImuSample> imu = scenario.interval(t);
    standstill.addFrame(t, imu, scenario.points(t));
    rest_pose.addFrame(t, imu, standstill);
    if (first_pose_time < 0.0 && rest_pose.pose()) first_pose_time = t;
  }
};

TEST(RestStartPose, AtRestThePoseIsLevelAtTheOriginWithTheMeanRateAsGyroBias) {
  const Scenario scenario;
  RestRun run;
  run.rest_pose.addFrame(0.0, {}, run.standstill);
  EXPECT_FALSE(run.rest_pose.pose()) << "no pose before a rest";
  for (double t = kFrameInterval; t <= 0.9; t += kFrameInterval) run.frame(scenario, t);
  std::printf("first pose %.2f s after the start (detector minimum 0.3 s)\n",
              run.first_pose_time);
  ASSERT_TRUE(run.rest_pose.pose());
  EXPECT_LE(run.first_pose_time, 0.5);
  const BodyState& s = *run.rest_pose.pose();
  EXPECT_LT(s.p.norm(), 1e-12);
  EXPECT_LT(s.v.norm(), 1e-12);
  EXPECT_LT((s.bg - scenario.gyro_bias).norm(), 1e-9);
  // Level in the sense of the measured specific force: R f points up (the bias is in the tilt).
  const Eigen::Vector3d f = scenario.R_true.transpose() * kGravity + scenario.accel_bias;
  EXPECT_LT((s.R * f).normalized().head<2>().norm(), 1e-9);
  // The true tilt is off by about |bias| / g.
  const Eigen::Vector3d up_true = scenario.R_true.transpose() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d up_est = s.R.transpose() * Eigen::Vector3d::UnitZ();
  const double tilt_error = std::acos(std::min(1.0, up_true.dot(up_est)));
  std::printf("tilt error %.4f rad, bias / g %.4f rad\n", tilt_error,
              scenario.accel_bias.norm() / kG);
  EXPECT_LT(tilt_error, scenario.accel_bias.norm() / kG);
}

TEST(RestStartPose, TheTiltIsTheNewestOneWhenThePlatformSettles) {
  // 0.4 deg over a 2.5 s rest (EuRoC V2_01's ground truth): the rotation is too slow for the
  // rest detection, and the motion starts from the newest tilt.
  Scenario scenario;
  scenario.rest_end = 2.5;
  scenario.settle_rate = 0.4 * M_PI / 180.0 / 2.5;
  scenario.accel_bias.setZero();
  RestRun run;
  for (double t = kFrameInterval; t <= scenario.rest_end - 1e-9; t += kFrameInterval) {
    run.frame(scenario, t);
  }
  ASSERT_TRUE(run.rest_pose.pose());
  const BodyState& s = *run.rest_pose.pose();
  const Eigen::Vector3d up_true =
      scenario.attitude(s.timestamp).transpose() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d up_est = s.R.transpose() * Eigen::Vector3d::UnitZ();
  const double tilt_error = std::acos(std::min(1.0, up_true.dot(up_est)));
  const double settled = scenario.settle_rate * (s.timestamp - scenario.rest_end + 2.4);
  std::printf("settling: tilt error %.5f rad at the rest end, the platform settled %.5f rad\n",
              tilt_error, settled);
  // The mean over the whole rest would be off by half the settling.
  EXPECT_LT(tilt_error, 0.25 * settled);
}

TEST(RestStartPose, CovarianceKnowsTheTiltOnlyAsWellAsTheBiasPrior) {
  const Scenario scenario;
  RestStartPoseOptions options;
  options.accel_bias_sigma = 0.1;
  RestRun run(options);
  for (double t = kFrameInterval; t <= 0.9; t += kFrameInterval) run.frame(scenario, t);
  ASSERT_TRUE(run.rest_pose.covariance());
  const RestStartPose::Covariance& P = *run.rest_pose.covariance();
  EXPECT_LT((P - P.transpose()).norm(), 1e-15);
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<RestStartPose::Covariance>(P).eigenvalues().minCoeff(),
            -1e-15);
  // Tilt about two horizontal body axes at sigma / g each, yaw at yaw_sigma.
  const BodyState& s = *run.rest_pose.pose();
  const Eigen::Matrix3d tilt = P.block<3, 3>(kOffsetR, kOffsetR);
  const Eigen::Vector3d up_body = s.R.transpose() * Eigen::Vector3d::UnitZ();
  Eigen::Vector3d horizontal = up_body.cross(Eigen::Vector3d::UnitX()).normalized();
  EXPECT_NEAR(std::sqrt(horizontal.dot(tilt * horizontal)), 0.1 / scenario.interval(0.1)[0].acc.norm(),
              1e-9);
  EXPECT_NEAR(std::sqrt(up_body.dot(tilt * up_body)), options.yaw_sigma, 1e-9);
}

TEST(RestStartPose, DeadReckonsAfterTheRestThenHoldsAndStopsPublishing) {
  const Scenario scenario;
  RestStartPoseOptions options;
  options.max_dead_reckoning = 1.0;
  options.max_prediction = 2.0;
  RestRun run(options);
  double t = kFrameInterval;
  for (; t <= scenario.rest_end + 1e-9; t += kFrameInterval) run.frame(scenario, t);
  ASSERT_TRUE(run.rest_pose.pose());
  // The world's yaw is the rest pose's (zero): truth is compared in that frame.
  const double yaw_offset = yawOf(run.rest_pose.pose()->R) - yawOf(scenario.R_true);
  const Eigen::Matrix3d to_estimate_world =
      Eigen::AngleAxisd(yaw_offset, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (; t <= scenario.rest_end + 0.9; t += kFrameInterval) run.frame(scenario, t);
  ASSERT_TRUE(run.rest_pose.pose());
  // Without rotation the bias hidden in the tilt cancels in the dead reckoning: what is left is
  // the tilt error turning the acceleration (~0.01 rad of 1.1 m/s^2). Ignoring the bias would be
  // off by 0.5 |b| t^2 = 2 cm.
  const double error =
      (run.rest_pose.pose()->p - to_estimate_world * scenario.position(t - kFrameInterval)).norm();
  const double travelled = scenario.position(t - kFrameInterval).norm();
  std::printf("dead reckoning after %.2f s: %.4f m error over %.3f m travelled\n",
              t - kFrameInterval - scenario.rest_end, error, travelled);
  EXPECT_LT(error, 0.006);
  ASSERT_TRUE(run.rest_pose.covariance());
  EXPECT_GT((*run.rest_pose.covariance())(kOffsetP, kOffsetP), 1e-6) << "grows with the motion";

  for (; t <= scenario.rest_end + 1.5; t += kFrameInterval) run.frame(scenario, t);
  EXPECT_FALSE(run.rest_pose.pose()) << "published beyond max_dead_reckoning";
  EXPECT_FALSE(run.rest_pose.covariance());
  // Still predicted (for placing the initialization) with a growing variance, then held.
  const auto& predictions = run.rest_pose.predictions();
  ASSERT_GE(predictions.size(), 2u);
  const RestStartPose::Prediction& newest = predictions.back();
  EXPECT_TRUE(std::isfinite(newest.position_variance));
  EXPECT_GT(newest.position_variance, predictions[predictions.size() - 2].position_variance);
  EXPECT_LT((newest.state.p - to_estimate_world * scenario.position(newest.timestamp)).norm(),
            0.02);
  for (; t <= scenario.rest_end + options.max_prediction + 0.2; t += kFrameInterval) {
    run.frame(scenario, t);
  }
  const RestStartPose::Prediction& held = predictions.back();
  EXPECT_TRUE(std::isinf(held.position_variance));
  EXPECT_LT((held.state.p - predictions[predictions.size() - 2].state.p).norm(), 1e-12)
      << "holds the position";
  EXPECT_LT(held.state.v.norm(), 1e-12);
  EXPECT_LE(predictions.size(), RestStartPose::kPredictions);

  run.rest_pose.reset();
  EXPECT_FALSE(run.rest_pose.started());
  EXPECT_TRUE(run.rest_pose.predictions().empty());
}

TEST(RestStartPose, ANewStreamStartsOver) {
  const Scenario scenario;
  RestRun run;
  for (double t = kFrameInterval; t <= 0.9; t += kFrameInterval) run.frame(scenario, t);
  ASSERT_TRUE(run.rest_pose.started());
  // The stream starts again from 0 (a bag played again): the old rest is forgotten, and the new
  // one gives a pose again once the detector has seen it.
  run.standstill.reset();
  run.first_pose_time = -1.0;
  for (double t = kFrameInterval; t <= 0.9; t += kFrameInterval) run.frame(scenario, t);
  EXPECT_GT(run.first_pose_time, 0.0);
  ASSERT_TRUE(run.rest_pose.pose());
  EXPECT_NEAR(run.rest_pose.pose()->timestamp, 0.9, kFrameInterval);
  EXPECT_LT(run.rest_pose.predictions().size(), 20u);
}

TEST(RestStartPose, AnImuGapEndsTheDeadReckoning) {
  const Scenario scenario;
  RestRun run;
  double t = kFrameInterval;
  for (; t <= scenario.rest_end + 1e-9; t += kFrameInterval) run.frame(scenario, t);
  ASSERT_TRUE(run.rest_pose.pose());
  const Eigen::Vector3d at_rest = run.rest_pose.pose()->p;
  // The next frame's samples bridge a gap (interpolated ends, MeasurementBuffer): they are not
  // motion the IMU measured.
  std::vector<ImuSample> bridged = scenario.interval(t);
  for (ImuSample& s : bridged) {
    s.bridged_gap = 0.6;
    s.acc += Eigen::Vector3d(1.0, 0.0, 0.0);  // an interpolation between vibrating ends
  }
  run.standstill.addFrame(t, bridged, scenario.points(t));
  run.rest_pose.addFrame(t, bridged, run.standstill);
  EXPECT_FALSE(run.rest_pose.pose()) << "published across an IMU gap";
  t += kFrameInterval;
  run.frame(scenario, t);
  EXPECT_FALSE(run.rest_pose.pose()) << "dead reckoning resumed after an IMU gap";
  const RestStartPose::Prediction& held = run.rest_pose.predictions().back();
  EXPECT_TRUE(std::isinf(held.position_variance));
  EXPECT_LT((held.state.p - at_rest).norm(), 1e-12);
}

TEST(RestStartPose, NoPoseForAStartInMotion) {
  Scenario scenario;
  scenario.rest_end = -1.0;
  RestRun run;
  for (double t = kFrameInterval; t <= 1.0; t += kFrameInterval) run.frame(scenario, t);
  EXPECT_FALSE(run.rest_pose.started());
  EXPECT_FALSE(run.rest_pose.pose());
  EXPECT_TRUE(run.rest_pose.predictions().empty());
}

TEST(RestStartPoseOptions, RejectsNonPositiveSigmas) {
  RestStartPoseOptions options;
  options.accel_bias_sigma = 0.0;
  EXPECT_THROW(options.validate(), std::invalid_argument);
  options = RestStartPoseOptions();
  options.max_dead_reckoning = -1.0;
  EXPECT_THROW(options.validate(), std::invalid_argument);
  options = RestStartPoseOptions();
  options.max_prediction = options.max_dead_reckoning / 2.0;
  EXPECT_THROW(options.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace vins_estimator
