// The published odometry covariance (odometry_covariance.h) is the state covariance pushed
// through the Jacobian of the published quantities: checked against a central-difference Jacobian
// of those quantities with respect to the error state, for both twist conventions.
#include "vins_estimator/odometry_covariance.h"

#include "vins_estimator/so3.h"

#include "random_state.h"

#include <gtest/gtest.h>

#include <cstdio>

namespace vins_estimator {
namespace {

using testing_support::RandomState;
using Vector15 = Eigen::Matrix<double, kImuStateSize, 1>;
using Vector12 = Eigen::Matrix<double, 12, 1>;

// The state moved by the error `d` ([dp, dtheta, dv, dba, dbg], dtheta right-multiplied).
BodyState perturbed(const BodyState& s, const Vector15& d) {
  BodyState out = s;
  out.p += d.segment<3>(kOffsetP);
  out.R = s.R * expQuaternion(d.segment<3>(kOffsetR)).toRotationMatrix();
  out.v += d.segment<3>(kOffsetV);
  out.ba += d.segment<3>(kOffsetBa);
  out.bg += d.segment<3>(kOffsetBg);
  return out;
}

// What the odometry message carries: position, the rotation error about the world axes (left),
// the linear velocity in the chosen frame and the bias-corrected rate.
Vector12 published(const BodyState& reference, const BodyState& s, const Eigen::Vector3d& gyro,
                   bool linear_in_body) {
  Vector12 out;
  out.segment<3>(0) = s.p;
  out.segment<3>(3) = logQuaternion(Eigen::Quaterniond(s.R * reference.R.transpose()));
  out.segment<3>(6) = linear_in_body ? Eigen::Vector3d(s.R.transpose() * s.v) : s.v;
  out.segment<3>(9) = gyro - s.bg;
  return out;
}

Eigen::Matrix<double, 12, kImuStateSize> numericJacobian(const BodyState& s,
                                                         const Eigen::Vector3d& gyro,
                                                         bool linear_in_body) {
  constexpr double kStep = 1e-6;
  Eigen::Matrix<double, 12, kImuStateSize> J;
  for (int k = 0; k < kImuStateSize; ++k) {
    Vector15 d = Vector15::Zero();
    d(k) = kStep;
    J.col(k) = (published(s, perturbed(s, d), gyro, linear_in_body) -
                published(s, perturbed(s, -d), gyro, linear_in_body)) /
               (2.0 * kStep);
  }
  return J;
}

struct Case {
  BodyState state;
  StateCovariance covariance;
};

Case randomCase(unsigned seed) {
  RandomState random(seed);
  Case c;
  c.state.p = random.vector(5.0);
  c.state.R = random.rotation().toRotationMatrix();
  c.state.v = random.vector(2.0);
  c.state.ba = random.vector(0.1);
  c.state.bg = random.vector(0.01);
  Eigen::Matrix<double, kImuStateSize, kImuStateSize> A;
  for (int r = 0; r < kImuStateSize; ++r) {
    for (int col = 0; col < kImuStateSize; ++col) A(r, col) = random.uniform(-0.1, 0.1);
  }
  c.covariance = A * A.transpose() + 1e-4 * StateCovariance::Identity();  // correlated, SPD
  return c;
}

TEST(OdometryCovariance, IsTheStateCovarianceThroughTheNumericJacobian) {
  const Eigen::Vector3d gyro(0.3, -0.2, 0.1);
  double worst = 0.0;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const Case c = randomCase(seed);
    for (const bool in_body : {false, true}) {
      TwistConvention twist;
      twist.linear_in_body_frame = in_body;
      twist.has_angular_rate = true;
      twist.gyro_noise_sigma = 0.0;
      const OdometryCovariance out = odometryCovariance(c.state, c.covariance, twist);
      const auto J = numericJacobian(c.state, gyro, in_body);
      const Eigen::Matrix<double, 12, 12> expected = J * c.covariance * J.transpose();
      const double scale = expected.cwiseAbs().maxCoeff();
      const double pose_error = (out.pose - expected.topLeftCorner<6, 6>()).cwiseAbs().maxCoeff();
      const double twist_error =
          (out.twist - expected.bottomRightCorner<6, 6>()).cwiseAbs().maxCoeff();
      worst = std::max({worst, pose_error / scale, twist_error / scale});
      EXPECT_LT(pose_error, 1e-7 * scale) << "seed " << seed << " body " << in_body;
      EXPECT_LT(twist_error, 1e-7 * scale) << "seed " << seed << " body " << in_body;
      EXPECT_EQ(out.pose, out.pose.transpose());
      EXPECT_EQ(out.twist, out.twist.transpose());
    }
  }
  std::printf("  figure: worst relative difference to the numeric propagation %.2e (threshold "
              "1e-7)\n", worst);
}

TEST(OdometryCovariance, RateNoiseAddsToTheBiasAndAnUnpublishedRateIsUnknown) {
  const Case c = randomCase(7);
  TwistConvention twist;
  twist.has_angular_rate = true;
  twist.gyro_noise_sigma = 0.0;
  const OdometryCovariance noiseless = odometryCovariance(c.state, c.covariance, twist);
  twist.gyro_noise_sigma = 0.02;
  const OdometryCovariance noisy = odometryCovariance(c.state, c.covariance, twist);
  const Eigen::Matrix<double, 6, 6> added = noisy.twist - noiseless.twist;
  EXPECT_NEAR((added.bottomRightCorner<3, 3>() - 4e-4 * Eigen::Matrix3d::Identity()).norm(), 0.0,
              1e-15);
  EXPECT_NEAR(added.topRows<3>().norm(), 0.0, 1e-15);
  EXPECT_EQ(noisy.pose, noiseless.pose);

  twist.has_angular_rate = false;
  const OdometryCovariance no_rate = odometryCovariance(c.state, c.covariance, twist);
  const Eigen::Matrix3d linear = no_rate.twist.topLeftCorner(3, 3);
  const Eigen::Matrix3d rate = no_rate.twist.bottomRightCorner(3, 3);
  const Eigen::Matrix3d cross = no_rate.twist.topRightCorner(3, 3);
  EXPECT_EQ(linear, Eigen::Matrix3d(noiseless.twist.topLeftCorner(3, 3)));
  EXPECT_EQ(rate, Eigen::Matrix3d(kUnknownVariance * Eigen::Matrix3d::Identity()));
  EXPECT_TRUE(cross.isZero(0.0));
}

TEST(OdometryCovariance, AttitudeOnlyKnowsRollAndPitch) {
  TwistConvention twist;
  twist.has_angular_rate = true;
  twist.gyro_noise_sigma = 0.01;
  const OdometryCovariance out = attitudeOnlyCovariance(0.02, twist);
  Eigen::Matrix<double, 6, 1> pose;
  pose << kUnknownVariance, kUnknownVariance, kUnknownVariance, 4e-4, 4e-4, kUnknownVariance;
  EXPECT_EQ(out.pose.diagonal(), pose);
  EXPECT_TRUE((out.pose - Eigen::Matrix<double, 6, 6>(pose.asDiagonal())).isZero(0.0));
  EXPECT_EQ(out.twist.diagonal().head<3>(), Eigen::Vector3d::Constant(kUnknownVariance));
  EXPECT_NEAR(out.twist(3, 3), 1e-4, 1e-18);
}

}  // namespace
}  // namespace vins_estimator
