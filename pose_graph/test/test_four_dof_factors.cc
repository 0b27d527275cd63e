// The 4-DOF edge residual: values, wrap at +-pi, autodiff Jacobians against central differences,
// and the yaw manifold.
#include "pose_graph/four_dof_factors.h"

#include <gtest/gtest.h>

#include <memory>
#include <random>

namespace pose_graph {
namespace {

struct EdgeState {
  double yaw_i = 0.0, yaw_j = 0.0;
  Eigen::Vector3d t_i = Eigen::Vector3d::Zero(), t_j = Eigen::Vector3d::Zero();
};

Eigen::Vector4d evaluate(const ceres::CostFunction& cost, EdgeState s,
                         std::vector<Eigen::MatrixXd>* jacobians = nullptr) {
  const double* parameters[4] = {&s.yaw_i, s.t_i.data(), &s.yaw_j, s.t_j.data()};
  Eigen::Vector4d residual;
  if (!jacobians) {
    EXPECT_TRUE(cost.Evaluate(parameters, residual.data(), nullptr));
    return residual;
  }
  const int sizes[4] = {1, 3, 1, 3};
  std::vector<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> rows;
  double* blocks[4];
  for (int b = 0; b < 4; ++b) {
    rows.emplace_back(4, sizes[b]);
    blocks[b] = rows.back().data();
  }
  EXPECT_TRUE(cost.Evaluate(parameters, residual.data(), blocks));
  jacobians->assign(rows.begin(), rows.end());
  return residual;
}

TEST(FourDofEdge, ResidualIsZeroAtTheMeasurement) {
  const Eigen::Matrix3d R_i = rotationFromYawPitchRoll(2.5, 0.1, -0.2);
  EdgeState s;
  s.yaw_i = 2.5;
  s.yaw_j = -2.9;  // 0.88 rad further, across +pi
  s.t_i = Eigen::Vector3d(1.0, 2.0, 0.5);
  s.t_j = Eigen::Vector3d(1.5, 1.0, 0.7);
  FourDofEdgeMeasurement m;
  m.relative_t = R_i.transpose() * (s.t_j - s.t_i);
  m.relative_yaw = wrapAngle(s.yaw_j - s.yaw_i);
  m.pitch_i = 0.1;
  m.roll_i = -0.2;
  EXPECT_NEAR(m.relative_yaw, 2.0 * M_PI - 5.4, 1e-12);
  std::unique_ptr<ceres::CostFunction> cost(FourDofEdgeResidual::create(m));
  EXPECT_LT(evaluate(*cost, s).norm(), 1e-12);
  // 1 deg of yaw error weighs as 0.1 m (the original's degrees / 10).
  s.yaw_j = wrapAngle(s.yaw_j + M_PI / 180.0);
  EXPECT_NEAR(evaluate(*cost, s)[3], 0.1, 1e-12);
}

TEST(FourDofEdge, YawResidualWrapsAtPi) {
  FourDofEdgeMeasurement m;
  m.relative_yaw = 0.02;
  std::unique_ptr<ceres::CostFunction> cost(FourDofEdgeResidual::create(m));
  EdgeState s;
  s.yaw_i = M_PI - 0.01;
  s.yaw_j = -M_PI + 0.01;  // 0.02 rad further, not -2 pi + 0.02
  EXPECT_LT(std::abs(evaluate(*cost, s)[3]), 1e-12);
  s.yaw_j = -M_PI + 0.03;
  EXPECT_NEAR(evaluate(*cost, s)[3], 0.02 * kYawResidualWeight, 1e-12);
}

TEST(FourDofEdge, JacobiansMatchCentralDifferences) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  for (int trial = 0; trial < 20; ++trial) {
    FourDofEdgeMeasurement m;
    m.relative_t = Eigen::Vector3d(u(rng), u(rng), u(rng));
    m.relative_yaw = u(rng) * 0.3;
    m.pitch_i = u(rng) * 0.2;
    m.roll_i = u(rng) * 0.2;
    std::unique_ptr<ceres::CostFunction> cost(FourDofEdgeResidual::create(m));
    EdgeState s;
    s.yaw_i = u(rng);
    s.yaw_j = trial < 5 ? wrapAngle(s.yaw_i + M_PI - 1e-3) : u(rng);  // near the wrap too
    s.t_i = Eigen::Vector3d(u(rng), u(rng), u(rng));
    s.t_j = Eigen::Vector3d(u(rng), u(rng), u(rng));
    std::vector<Eigen::MatrixXd> analytic;
    evaluate(*cost, s, &analytic);
    const double h = 1e-6;
    for (int b = 0; b < 4; ++b) {
      for (int c = 0; c < analytic[b].cols(); ++c) {
        EdgeState plus = s, minus = s;
        double* p_plus[4] = {&plus.yaw_i, plus.t_i.data(), &plus.yaw_j, plus.t_j.data()};
        double* p_minus[4] = {&minus.yaw_i, minus.t_i.data(), &minus.yaw_j, minus.t_j.data()};
        p_plus[b][c] += h;
        p_minus[b][c] -= h;
        const Eigen::Vector4d numeric = (evaluate(*cost, plus) - evaluate(*cost, minus)) / (2 * h);
        EXPECT_LT((analytic[b].col(c) - numeric).norm(), 1e-6)
            << "trial " << trial << " block " << b << " column " << c;
      }
    }
  }
}

TEST(YawManifold, PlusAndMinusWrap) {
  YawManifold manifold;
  const double x = M_PI - 0.1, delta = 0.3;
  double y = 0.0, back = 0.0;
  ASSERT_TRUE(manifold.Plus(&x, &delta, &y));
  EXPECT_NEAR(y, -M_PI + 0.2, 1e-12);
  ASSERT_TRUE(manifold.Minus(&y, &x, &back));
  EXPECT_NEAR(back, delta, 1e-12);
  EXPECT_NEAR(wrapAngle(M_PI), M_PI, 1e-15);
  EXPECT_NEAR(wrapAngle(-M_PI), M_PI, 1e-15);
  EXPECT_NEAR(wrapAngle(7.0 * M_PI + 0.5), -M_PI + 0.5, 1e-12);
}

TEST(YawPitchRoll, RoundTrip) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const double yaw = u(rng) * M_PI, pitch = u(rng) * 1.4, roll = u(rng) * M_PI;
    const Eigen::Matrix3d R = rotationFromYawPitchRoll(yaw, pitch, roll);
    const Eigen::Matrix3d expected = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                                      Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                                      Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                                         .toRotationMatrix();
    EXPECT_LT((R - expected).norm(), 1e-12);
    const YawPitchRoll ypr = yawPitchRollOf(R);
    EXPECT_NEAR(ypr.yaw, yaw, 1e-9);
    EXPECT_NEAR(ypr.pitch, pitch, 1e-9);
    EXPECT_NEAR(ypr.roll, roll, 1e-9);
  }
}

}  // namespace
}  // namespace pose_graph
