// ImuFactor: zero residual at consistent states, analytic Jacobians against central differences
// through the manifold at random states, and error handling.
#include "vins_estimator/factor/imu_factor.h"

#include "numeric_jacobian.h"
#include "random_state.h"
#include "synthetic_motion.h"
#include "vins_estimator/so3.h"

#include <gtest/gtest.h>

#include <cstdio>

namespace vins_estimator {
namespace {

using testing_support::RandomState;
using testing_support::SmoothTrajectory;

const Eigen::Vector3d kGravity(0.0, 0.0, 9.81);

ImuPreintegration preintegrate(const SmoothTrajectory& trajectory, double t0, double duration,
                               const Eigen::Vector3d& ba, const Eigen::Vector3d& bg) {
  Eigen::Vector3d acc, gyr;
  trajectory.imu(t0, kGravity, ba, bg, &acc, &gyr);
  ImuPreintegration pre(acc, gyr, ba, bg, ImuNoise(), kGravity);
  const int steps = static_cast<int>(std::lround(duration * 200.0));
  const double dt = duration / steps;
  for (int k = 1; k <= steps; ++k) {
    trajectory.imu(t0 + k * dt, kGravity, ba, bg, &acc, &gyr);
    pre.push(dt, acc, gyr);
  }
  return pre;
}

struct ImuStates {
  double pose_i[7], speed_bias_i[9], pose_j[7], speed_bias_j[9];
  std::vector<double*> blocks() { return {pose_i, speed_bias_i, pose_j, speed_bias_j}; }
};

void writeSpeedBias(const Eigen::Vector3d& v, const Eigen::Vector3d& ba, const Eigen::Vector3d& bg,
                    double* out) {
  Eigen::Map<Eigen::Matrix<double, 9, 1>> m(out);
  m << v, ba, bg;
}

TEST(ImuFactor, ResidualIsZeroAtConsistentStates) {
  const SmoothTrajectory trajectory = SmoothTrajectory().scaled(2.0, 2.0);
  const Eigen::Vector3d ba(0.05, -0.03, 0.08), bg(0.01, -0.02, 0.005);
  const double t0 = 0.4, T = 0.1;  // one camera interval
  const ImuPreintegration pre = preintegrate(trajectory, t0, T, ba, bg);
  const ImuFactor factor(pre);
  const auto s0 = trajectory.at(t0);

  // States built from the preintegrated deltas themselves (eq. 25): exactly consistent.
  ImuStates exact;
  const Eigen::Vector3d pj = s0.p + s0.v * T - 0.5 * kGravity * T * T + s0.q * pre.deltaP();
  const Eigen::Vector3d vj = s0.v - kGravity * T + s0.q * pre.deltaV();
  testing_support::writePose(s0.p, s0.q, exact.pose_i);
  testing_support::writePose(pj, s0.q * pre.deltaQ(), exact.pose_j);
  writeSpeedBias(s0.v, ba, bg, exact.speed_bias_i);
  writeSpeedBias(vj, ba, bg, exact.speed_bias_j);
  const Eigen::VectorXd r_exact = testing_support::evaluateResidual(factor, exact.blocks());

  // The true trajectory: zero up to the mid-point integration error, which must be far below the
  // noise (weighted residual in units of standard deviations).
  ImuStates truth;
  const auto s1 = trajectory.at(t0 + T);
  testing_support::writePose(s0.p, s0.q, truth.pose_i);
  testing_support::writePose(s1.p, s1.q, truth.pose_j);
  writeSpeedBias(s0.v, ba, bg, truth.speed_bias_i);
  writeSpeedBias(s1.v, ba, bg, truth.speed_bias_j);
  const Eigen::VectorXd r_truth = testing_support::evaluateResidual(factor, truth.blocks());
  std::printf("  figure: weighted residual at consistent states = %.2e (threshold 1e-9)\n",
              r_exact.norm());
  std::printf("  figure: weighted residual at the true trajectory = %.2e sigma (threshold 0.1)\n",
              r_truth.norm());
  EXPECT_LT(r_exact.norm(), 1e-9);
  EXPECT_LT(r_truth.norm(), 0.1);
  // Sanity: a 1 cm position error of frame j is very visible.
  truth.pose_j[0] += 0.01;
  EXPECT_GT(testing_support::evaluateResidual(factor, truth.blocks()).norm(), 10.0);
}

TEST(ImuFactor, AnalyticJacobiansMatchNumeric) {
  const SmoothTrajectory trajectory = SmoothTrajectory().scaled(2.0, 3.0);
  RandomState random(42);
  double worst = 0.0;
  for (int trial = 0; trial < 30; ++trial) {
    const Eigen::Vector3d ba = random.vector(0.1), bg = random.vector(0.02);
    const ImuPreintegration pre = preintegrate(trajectory, random.uniform(0.0, 5.0),
                                               random.uniform(0.05, 1.0), ba, bg);
    const ImuFactor factor(pre);
    ImuStates s;
    random.pose(3.0, M_PI, s.pose_i);
    random.pose(3.0, M_PI, s.pose_j);
    // Biases away from the linearization point so the bias correction is exercised.
    writeSpeedBias(random.vector(2.0), ba + random.vector(0.05), bg + random.vector(0.01), s.speed_bias_i);
    writeSpeedBias(random.vector(2.0), random.vector(0.1), random.vector(0.02), s.speed_bias_j);
    const auto analytic = testing_support::analyticTangentJacobians(factor, s.blocks());
    const auto numeric = testing_support::numericTangentJacobians(factor, s.blocks());
    worst = std::max(worst, testing_support::maxRelativeJacobianError(analytic, numeric));
  }
  std::printf("  figure: ImuFactor max relative Jacobian error = %.2e (threshold 1e-5)\n", worst);
  EXPECT_LT(worst, 1e-5);
}

// The 7th (quaternion w) column of pose Jacobians is zero by the PoseManifold convention.
TEST(ImuFactor, PoseJacobianSeventhColumnIsZero) {
  const ImuPreintegration pre = preintegrate(SmoothTrajectory(), 0.0, 0.1, Eigen::Vector3d::Zero(),
                                             Eigen::Vector3d::Zero());
  const ImuFactor factor(pre);
  RandomState random(1);
  ImuStates s;
  random.pose(1.0, 1.0, s.pose_i);
  random.pose(1.0, 1.0, s.pose_j);
  writeSpeedBias(random.vector(1.0), random.vector(0.1), random.vector(0.01), s.speed_bias_i);
  writeSpeedBias(random.vector(1.0), random.vector(0.1), random.vector(0.01), s.speed_bias_j);
  Eigen::Matrix<double, 15, 7, Eigen::RowMajor> J0, J2;
  Eigen::Matrix<double, 15, 9, Eigen::RowMajor> J1, J3;
  double* jacobians[4] = {J0.data(), J1.data(), J2.data(), J3.data()};
  J0.setConstant(1.0);
  J2.setConstant(1.0);
  double r[15];
  ASSERT_TRUE(factor.Evaluate(s.blocks().data(), r, jacobians));
  EXPECT_EQ(J0.col(6).norm(), 0.0);
  EXPECT_EQ(J2.col(6).norm(), 0.0);
  // Residual-only evaluation gives the same residual.
  double r2[15];
  ASSERT_TRUE(factor.Evaluate(s.blocks().data(), r2, nullptr));
  for (int i = 0; i < 15; ++i) EXPECT_EQ(r2[i], r[i]);
}

TEST(ImuFactor, RejectsEmptyInterval) {
  const ImuPreintegration empty(kGravity, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                                Eigen::Vector3d::Zero(), ImuNoise(), kGravity);
  EXPECT_THROW(ImuFactor factor(empty), std::invalid_argument);
}

}  // namespace
}  // namespace vins_estimator
