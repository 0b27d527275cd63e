// The IMU-only attitude published before the first initialization (imu_attitude_filter.h):
// roll and pitch settle on gravity, yaw follows the gyro, a gap restarts it, bad samples are
// ignored, and its stated tilt error grows while the vehicle accelerates.
#include "vins_estimator/imu_attitude_filter.h"

#include "vins_estimator/so3.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

namespace vins_estimator {
namespace {

constexpr double kG = 9.81;
constexpr double kRate = 200.0;

// A body at rest with body-to-world rotation `R`: specific force R^T (0, 0, g).
ImuSample atRest(double t, const Eigen::Matrix3d& R, const Eigen::Vector3d& gyr = {0, 0, 0}) {
  ImuSample s;
  s.t = t;
  s.acc = R.transpose() * Eigen::Vector3d(0, 0, kG);
  s.gyr = gyr;
  return s;
}

// The angle (rad) between the filter's up direction in the body frame and the true one.
double tiltError(const ImuAttitudeFilter& filter, const Eigen::Matrix3d& R) {
  const Eigen::Vector3d up_estimated = filter.orientation().conjugate() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d up_true = R.transpose() * Eigen::Vector3d::UnitZ();
  return std::acos(std::min(1.0, up_estimated.dot(up_true)));
}

double yawOf(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d R = q.toRotationMatrix();
  return std::atan2(R(1, 0), R(0, 0));
}

TEST(ImuAttitudeFilter, LevelsOnGravityFromTheFirstSample) {
  const Eigen::Matrix3d R =
      (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitY()))
          .toRotationMatrix();
  ImuAttitudeFilter filter(kG);
  EXPECT_FALSE(filter.hasAttitude());
  ASSERT_TRUE(filter.addImu(atRest(0.0, R)));
  ASSERT_TRUE(filter.hasAttitude());
  EXPECT_LT(tiltError(filter, R), 1e-9);
  EXPECT_NEAR(yawOf(filter.orientation()), 0.0, 1e-9);  // yaw starts at 0
  EXPECT_NEAR(filter.tiltSigma(), ImuAttitudeFilter::kMinTiltSigma, 1e-12);
}

TEST(ImuAttitudeFilter, PullsAWrongTiltBackToGravity) {
  // Start level, then the body is at rest tilted by 0.2 rad: the gyro saw nothing (a filter
  // started on a bad sample), so only the accelerometer can correct it.
  ImuAttitudeFilter filter(kG);
  ASSERT_TRUE(filter.addImu(atRest(0.0, Eigen::Matrix3d::Identity())));
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const double initial = tiltError(filter, R);
  for (int k = 1; k <= 5 * kRate; ++k) filter.addImu(atRest(k / kRate, R));
  std::printf("  figure: tilt error %.4f rad -> %.2e rad after 5 time constants (threshold "
              "0.2 exp(-5) = 1.3e-3)\n", initial, tiltError(filter, R));
  EXPECT_NEAR(initial, 0.2, 1e-9);
  EXPECT_LT(tiltError(filter, R), 0.2 * std::exp(-5.0) * 1.1);
}

TEST(ImuAttitudeFilter, YawFollowsTheGyro) {
  ImuAttitudeFilter filter(kG);
  const double yaw_rate = 0.5;  // rad/s about the world's (and the level body's) z axis
  for (int k = 0; k <= 2 * kRate; ++k) {
    const double t = k / kRate;
    const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw_rate * t, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    ASSERT_TRUE(filter.addImu(atRest(t, R, Eigen::Vector3d(0, 0, yaw_rate))));
  }
  EXPECT_NEAR(yawOf(filter.orientation()), 1.0, 1e-6);
  EXPECT_EQ(filter.angularVelocity(), Eigen::Vector3d(0, 0, yaw_rate));
}

TEST(ImuAttitudeFilter, IgnoresBadSamplesAndRestartsAfterAGap) {
  ImuAttitudeFilter filter(kG);
  const Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  ASSERT_TRUE(filter.addImu(atRest(1.0, R)));
  for (int k = 1; k <= 20; ++k) filter.addImu(atRest(1.0 + k / kRate, R, Eigen::Vector3d(0, 0, 1)));
  const double yaw = yawOf(filter.orientation());
  EXPECT_NEAR(yaw, 0.1, 1e-6);

  ImuSample nan_sample = atRest(2.0, R);
  nan_sample.acc.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(filter.addImu(nan_sample));
  EXPECT_FALSE(filter.addImu(atRest(1.05, R)));  // older than the last
  EXPECT_FALSE(filter.addImu(atRest(1.1, R)));   // duplicated
  EXPECT_EQ(filter.time(), 1.1);
  EXPECT_NEAR(yawOf(filter.orientation()), yaw, 1e-12);

  // A gap longer than kMaxStep: the gyro cannot be integrated across it, the filter restarts.
  const Eigen::Matrix3d tilted = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitX()).toRotationMatrix();
  ASSERT_TRUE(filter.addImu(atRest(1.1 + 2 * ImuAttitudeFilter::kMaxStep, tilted)));
  EXPECT_LT(tiltError(filter, tilted), 1e-9);
  EXPECT_NEAR(yawOf(filter.orientation()), 0.0, 1e-9);

  // Free fall gives no gravity to level on: no attitude until a usable sample.
  filter.reset();
  ImuSample falling = atRest(5.0, R);
  falling.acc.setZero();
  EXPECT_FALSE(filter.addImu(falling));
  EXPECT_FALSE(filter.hasAttitude());
  EXPECT_TRUE(filter.addImu(atRest(5.005, R)));
}

TEST(ImuAttitudeFilter, StatesALargerTiltErrorWhileAccelerating) {
  ImuAttitudeFilter filter(kG);
  const Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  for (int k = 0; k <= kRate; ++k) filter.addImu(atRest(k / kRate, R));
  const double at_rest = filter.tiltSigma();
  // 3 m/s^2 forward: the accelerometer no longer shows gravity alone.
  double t = 1.0;
  for (int k = 1; k <= kRate; ++k) {
    ImuSample s = atRest(t + k / kRate, R);
    s.acc.x() += 3.0;
    filter.addImu(s);
  }
  const double accelerating = filter.tiltSigma();
  std::printf("  figure: tilt sigma at rest %.4f rad, while accelerating %.4f rad; tilt error "
              "%.2e rad\n", at_rest, accelerating, tiltError(filter, R));
  EXPECT_NEAR(at_rest, ImuAttitudeFilter::kMinTiltSigma, 1e-6);
  // It does turn toward the acceleration as if it were a tilt, but by less than it says it may.
  EXPECT_GT(accelerating, 0.05);
  EXPECT_GT(tiltError(filter, R), 0.01);
  EXPECT_LT(tiltError(filter, R), accelerating);
}

}  // namespace
}  // namespace vins_estimator
