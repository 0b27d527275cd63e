// SO(3) helpers and PoseManifold: Exp/Log and (+)/(-) round trips, right Jacobians against
// numeric differentiation, and the PlusJacobian / MinusJacobian convention.
#include "vins_estimator/factor/pose_manifold.h"

#include "random_state.h"
#include "vins_estimator/so3.h"

#include <gtest/gtest.h>

#include <cstdio>

namespace vins_estimator {
namespace {

using testing_support::RandomState;

TEST(So3, ExpLogRoundTripAndJacobians) {
  RandomState random(7);
  double worst_round_trip = 0.0, worst_jr = 0.0, worst_jr_inv = 0.0;
  const double h = 1e-6;
  for (int trial = 0; trial < 200; ++trial) {
    // Angles from tiny (Taylor branches) to nearly pi.
    const double angle = trial < 20 ? std::pow(10.0, -12 + trial * 0.5) : random.uniform(0.0, 3.1);
    const Eigen::Vector3d theta = random.vector(1.0).normalized() * angle;
    worst_round_trip = std::max(worst_round_trip, (logQuaternion(expQuaternion(theta)) - theta).norm());
    // Jr: Exp(theta + d) = Exp(theta) Exp(Jr d);  Jr^-1: Log(Exp(theta) Exp(d)) = theta + Jr^-1 d.
    Eigen::Matrix3d Jr_numeric, Jr_inv_numeric;
    for (int c = 0; c < 3; ++c) {
      const Eigen::Vector3d d = Eigen::Vector3d::Unit(c) * h;
      const Eigen::Quaterniond q = expQuaternion(theta);
      Jr_numeric.col(c) = (logQuaternion(q.conjugate() * expQuaternion(theta + d)) -
                           logQuaternion(q.conjugate() * expQuaternion(theta - d))) / (2 * h);
      Jr_inv_numeric.col(c) = (logQuaternion(q * expQuaternion(d)) -
                               logQuaternion(q * expQuaternion(-d))) / (2 * h);
    }
    if (angle < 3.0) {  // Log's Jacobian blows up at pi
      worst_jr = std::max(worst_jr, (rightJacobianSO3(theta) - Jr_numeric).cwiseAbs().maxCoeff());
      worst_jr_inv = std::max(
          worst_jr_inv, (inverseRightJacobianSO3(theta) - Jr_inv_numeric).cwiseAbs().maxCoeff());
    }
  }
  // q and -q are the same rotation.
  const Eigen::Quaterniond q = expQuaternion(Eigen::Vector3d(0.3, -0.2, 0.1));
  EXPECT_LT((logQuaternion(Eigen::Quaterniond(-q.coeffs())) - logQuaternion(q)).norm(), 1e-15);
  std::printf("  figure: Log(Exp(theta)) max error = %.2e rad (threshold 1e-12)\n", worst_round_trip);
  std::printf("  figure: Jr max error vs numeric = %.2e (threshold 1e-8)\n", worst_jr);
  std::printf("  figure: Jr^-1 max error vs numeric = %.2e (threshold 1e-8)\n", worst_jr_inv);
  EXPECT_LT(worst_round_trip, 1e-12);
  EXPECT_LT(worst_jr, 1e-8);
  EXPECT_LT(worst_jr_inv, 1e-8);
}

TEST(So3, QuaternionMatrices) {
  RandomState random(3);
  const Eigen::Quaterniond p = random.rotation(), q = random.rotation();
  const Eigen::Vector4d pq = Eigen::Vector4d((p * q).w(), (p * q).x(), (p * q).y(), (p * q).z());
  const Eigen::Vector4d q_wxyz(q.w(), q.x(), q.y(), q.z());
  const Eigen::Vector4d p_wxyz(p.w(), p.x(), p.y(), p.z());
  const double left_error = (quaternionLeftMatrix(p) * q_wxyz - pq).norm();
  const double right_error = (quaternionRightMatrix(q) * p_wxyz - pq).norm();
  std::printf("  figure: L(p) q and R(q) p vs p*q error = %.2e / %.2e (threshold 1e-14)\n",
              left_error, right_error);
  EXPECT_LT(left_error, 1e-14);
  EXPECT_LT(right_error, 1e-14);
  EXPECT_LT((quaternionLeftMatrix(p).bottomRightCorner<3, 3>() - quaternionLeftVectorBlock(p)).norm(), 1e-15);
  EXPECT_LT((quaternionRightMatrix(q).bottomRightCorner<3, 3>() - quaternionRightVectorBlock(q)).norm(), 1e-15);
}

TEST(PoseManifold, PlusMinusRoundTrip) {
  RandomState random(11);
  const PoseManifold manifold;
  double worst_minus_plus = 0.0, worst_plus_minus = 0.0;
  for (int trial = 0; trial < 100; ++trial) {
    double x[7], y[7], z[7], d[6], back[6];
    random.pose(5.0, M_PI, x);
    random.pose(5.0, M_PI, y);
    Eigen::Map<Eigen::Matrix<double, 6, 1>> delta(d);
    delta << random.vector(2.0), random.vector(1.0).normalized() * random.uniform(0.0, 3.0);
    manifold.Plus(x, d, z);
    manifold.Minus(z, x, back);
    worst_minus_plus = std::max(worst_minus_plus, (Eigen::Map<Eigen::Matrix<double, 6, 1>>(back) - delta).norm());
    manifold.Minus(y, x, back);
    manifold.Plus(x, back, z);
    // Compare as rotations (q ~ -q).
    const Eigen::Quaterniond qy(Eigen::Map<const Eigen::Quaterniond>(y + 3));
    const Eigen::Quaterniond qz(Eigen::Map<const Eigen::Quaterniond>(z + 3));
    worst_plus_minus = std::max({worst_plus_minus, logQuaternion(qy.conjugate() * qz).norm(),
                                 (Eigen::Map<Eigen::Vector3d>(y) - Eigen::Map<Eigen::Vector3d>(z)).norm()});
  }
  std::printf("  figure: (x (+) d) (-) x - d max error = %.2e (threshold 1e-12)\n", worst_minus_plus);
  std::printf("  figure: x (+) (y (-) x) - y max error = %.2e (threshold 1e-12)\n", worst_plus_minus);
  EXPECT_LT(worst_minus_plus, 1e-12);
  EXPECT_LT(worst_plus_minus, 1e-12);
}

TEST(PoseManifold, JacobianConvention) {
  const PoseManifold manifold;
  EXPECT_EQ(manifold.AmbientSize(), 7);
  EXPECT_EQ(manifold.TangentSize(), 6);
  double x[7];
  RandomState random(5);
  random.pose(1.0, 2.0, x);
  Eigen::Matrix<double, 7, 6, Eigen::RowMajor> plus;
  Eigen::Matrix<double, 6, 7, Eigen::RowMajor> minus;
  manifold.PlusJacobian(x, plus.data());
  manifold.MinusJacobian(x, minus.data());
  Eigen::Matrix<double, 7, 6> expected_plus = Eigen::Matrix<double, 7, 6>::Zero();
  expected_plus.topRows<6>().setIdentity();
  EXPECT_EQ((plus - expected_plus).norm(), 0.0);
  EXPECT_EQ((minus * plus - Eigen::Matrix<double, 6, 6>::Identity()).norm(), 0.0);
}

// minusTangentJacobian = d((x (+) d) (-) x0)/dd, used by the marginalization prior.
TEST(PoseManifold, MinusTangentJacobianMatchesNumeric) {
  RandomState random(13);
  const PoseManifold manifold;
  const double h = 1e-6;
  double worst = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    double x[7], x0[7], xp[7], xm[7], dp[6], dm[6];
    random.pose(2.0, 2.5, x);
    random.pose(2.0, 2.5, x0);
    Eigen::Matrix<double, 6, 6> numeric;
    for (int c = 0; c < 6; ++c) {
      double d[6] = {0, 0, 0, 0, 0, 0};
      d[c] = h;
      manifold.Plus(x, d, xp);
      d[c] = -h;
      manifold.Plus(x, d, xm);
      manifold.Minus(xp, x0, dp);
      manifold.Minus(xm, x0, dm);
      numeric.col(c) = (Eigen::Map<Eigen::Matrix<double, 6, 1>>(dp) -
                        Eigen::Map<Eigen::Matrix<double, 6, 1>>(dm)) / (2 * h);
    }
    worst = std::max(worst, (PoseManifold::minusTangentJacobian(x, x0) - numeric).cwiseAbs().maxCoeff());
  }
  std::printf("  figure: minusTangentJacobian max error vs numeric = %.2e (threshold 1e-7)\n", worst);
  EXPECT_LT(worst, 1e-7);
}

}  // namespace
}  // namespace vins_estimator
