// Preintegration against an analytic trajectory: accuracy of the deltas, bias Jacobians against
// repropagation, covariance consistency (Monte Carlo NEES), and input validation.
#include "vins_estimator/imu_preintegration.h"

#include "synthetic_motion.h"
#include "vins_estimator/so3.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

namespace vins_estimator {
namespace {

using testing_support::MotionState;
using testing_support::SmoothTrajectory;

const Eigen::Vector3d kGravity(0.0, 0.0, 9.81);

ImuNoise configNoise() { return ImuNoise{0.08, 0.004, 4e-5, 2e-6}; }  // euroc_config.yaml

// Preintegrates the noise-free IMU of `trajectory` over [t0, t0 + duration] at `rate_hz`.
ImuPreintegration preintegrate(const SmoothTrajectory& trajectory, double t0, double duration,
                               double rate_hz, const Eigen::Vector3d& ba,
                               const Eigen::Vector3d& bg, const Eigen::Vector3d& linearized_ba,
                               const Eigen::Vector3d& linearized_bg) {
  Eigen::Vector3d acc, gyr;
  trajectory.imu(t0, kGravity, ba, bg, &acc, &gyr);
  ImuPreintegration pre(acc, gyr, linearized_ba, linearized_bg, configNoise(), kGravity);
  const int steps = static_cast<int>(std::lround(duration * rate_hz));
  const double dt = duration / steps;
  for (int k = 1; k <= steps; ++k) {
    trajectory.imu(t0 + k * dt, kGravity, ba, bg, &acc, &gyr);
    pre.push(dt, acc, gyr);
  }
  return pre;
}

struct DeltaErrors {
  double position, velocity, rotation;
};

DeltaErrors deltaErrors(const SmoothTrajectory& trajectory, double t0, double duration,
                        const ImuPreintegration& pre) {
  const MotionState s0 = trajectory.at(t0);
  const MotionState s1 = trajectory.at(t0 + duration);
  const Eigen::Quaterniond q0_inv = s0.q.conjugate();
  const double T = duration;
  const Eigen::Vector3d alpha = q0_inv * (s1.p - s0.p - s0.v * T + 0.5 * kGravity * T * T);
  const Eigen::Vector3d beta = q0_inv * (s1.v - s0.v + kGravity * T);
  const Eigen::Quaterniond gamma = q0_inv * s1.q;
  return {(pre.deltaP() - alpha).norm(), (pre.deltaV() - beta).norm(),
          logQuaternion(pre.deltaQ().conjugate() * gamma).norm()};
}

TEST(ImuPreintegration, DeltasMatchAnalyticMotion) {
  const SmoothTrajectory trajectory;
  const Eigen::Vector3d ba(0.05, -0.03, 0.08), bg(0.01, -0.02, 0.005);
  const double t0 = 0.37, T = 1.0;
  const ImuPreintegration pre = preintegrate(trajectory, t0, T, 200.0, ba, bg, ba, bg);
  const DeltaErrors e = deltaErrors(trajectory, t0, T, pre);
  std::printf("  figure: 200 Hz, 1 s: position error = %.2e m (threshold 1e-6)\n", e.position);
  std::printf("  figure: 200 Hz, 1 s: velocity error = %.2e m/s (threshold 1e-6)\n", e.velocity);
  std::printf("  figure: 200 Hz, 1 s: rotation error = %.2e rad (threshold 1e-6)\n", e.rotation);
  EXPECT_NEAR(pre.sumDt(), T, 1e-12);
  EXPECT_LT(e.position, 1e-6);
  EXPECT_LT(e.velocity, 1e-6);
  EXPECT_LT(e.rotation, 1e-6);
}

// The mid-point scheme is second order: halving dt divides the error by ~4. On a more vigorous
// motion (where 200 Hz is far from 1e-6) this shows the error is discretization, not a bug.
TEST(ImuPreintegration, ErrorIsSecondOrderInTimeStep) {
  const SmoothTrajectory trajectory = SmoothTrajectory().scaled(2.0, 3.0);
  const Eigen::Vector3d ba(0.05, -0.03, 0.08), bg(0.01, -0.02, 0.005);
  const double t0 = 0.2, T = 1.0;
  const DeltaErrors e200 =
      deltaErrors(trajectory, t0, T, preintegrate(trajectory, t0, T, 200.0, ba, bg, ba, bg));
  const DeltaErrors e400 =
      deltaErrors(trajectory, t0, T, preintegrate(trajectory, t0, T, 400.0, ba, bg, ba, bg));
  const DeltaErrors e1600 =
      deltaErrors(trajectory, t0, T, preintegrate(trajectory, t0, T, 1600.0, ba, bg, ba, bg));
  const double ratios[3] = {e200.position / e400.position, e200.velocity / e400.velocity,
                            e200.rotation / e400.rotation};
  std::printf("  figure: vigorous motion, 200 Hz errors p/v/q = %.2e / %.2e / %.2e\n",
              e200.position, e200.velocity, e200.rotation);
  for (double ratio : ratios) {
    std::printf("  figure: error ratio 200 Hz / 400 Hz = %.2f (threshold 3.5 .. 4.5)\n", ratio);
    EXPECT_GT(ratio, 3.5);
    EXPECT_LT(ratio, 4.5);
  }
  std::printf("  figure: vigorous motion, 1600 Hz max error = %.2e (threshold 1e-6)\n",
              std::max({e1600.position, e1600.velocity, e1600.rotation}));
  EXPECT_LT(std::max({e1600.position, e1600.velocity, e1600.rotation}), 1e-6);
}

// J's bias blocks against central differences of a full repropagation.
TEST(ImuPreintegration, BiasJacobiansMatchRepropagation) {
  const SmoothTrajectory trajectory = SmoothTrajectory().scaled(2.0, 2.0);
  const Eigen::Vector3d ba(0.05, -0.03, 0.08), bg(0.01, -0.02, 0.005);
  ImuPreintegration pre = preintegrate(trajectory, 0.1, 1.0, 200.0, ba, bg, ba, bg);
  const ImuPreintegration reference = pre;
  const double h = 1e-4;
  Eigen::Matrix<double, 9, 6> numeric;  // rows [dp, dtheta, dv], columns [dba, dbg]
  for (int c = 0; c < 6; ++c) {
    Eigen::Matrix<double, 9, 1> side[2];
    for (int s = 0; s < 2; ++s) {
      Eigen::Matrix<double, 6, 1> db = Eigen::Matrix<double, 6, 1>::Zero();
      db(c) = s == 0 ? h : -h;
      pre.repropagate(ba + db.head<3>(), bg + db.tail<3>());
      side[s] << pre.deltaP(), logQuaternion(reference.deltaQ().conjugate() * pre.deltaQ()),
          pre.deltaV();
    }
    numeric.col(c) = (side[0] - side[1]) / (2.0 * h);
  }
  const Eigen::Matrix<double, 9, 6> analytic =
      reference.jacobian().block<9, 6>(kOffsetP, kOffsetBa);
  const char* names[3][2] = {{"dp/dba", "dp/dbg"}, {"dq/dba", "dq/dbg"}, {"dv/dba", "dv/dbg"}};
  double worst = 0.0;
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 2; ++col) {
      const Eigen::Matrix3d A = analytic.block<3, 3>(3 * row, 3 * col);
      const Eigen::Matrix3d N = numeric.block<3, 3>(3 * row, 3 * col);
      if (row == 1 && col == 0) {  // the rotation does not depend on the accelerometer bias
        EXPECT_EQ(A.norm(), 0.0);
        EXPECT_LT(N.norm(), 1e-9);
        continue;
      }
      const double rel = (A - N).cwiseAbs().maxCoeff() / N.cwiseAbs().maxCoeff();
      std::printf("  figure: %s relative error = %.2e (threshold 1e-4)\n", names[row][col], rel);
      worst = std::max(worst, rel);
    }
  }
  EXPECT_LT(worst, 1e-4);
  // Repropagating with the original biases restores the original deltas exactly.
  pre.repropagate(ba, bg);
  EXPECT_EQ((pre.deltaP() - reference.deltaP()).norm(), 0.0);
  EXPECT_EQ((pre.covariance() - reference.covariance()).norm(), 0.0);
}

// First-order correction (eqs. 114-116) against repropagation: its error is second order in the
// bias change, so halving the change divides it by ~4.
TEST(ImuPreintegration, FirstOrderBiasCorrectionIsSecondOrderAccurate) {
  const SmoothTrajectory trajectory;
  const Eigen::Vector3d ba(0.05, -0.03, 0.08), bg(0.01, -0.02, 0.005);
  const Eigen::Vector3d dba(0.02, -0.01, 0.015), dbg(0.002, 0.001, -0.003);
  const ImuPreintegration pre = preintegrate(trajectory, 0.0, 1.0, 200.0, ba, bg, ba, bg);
  auto correctionError = [&](double scale) {
    const ImuPreintegration::CorrectedDelta c = pre.correctedDelta(ba + scale * dba, bg + scale * dbg);
    ImuPreintegration repropagated = pre;
    repropagated.repropagate(ba + scale * dba, bg + scale * dbg);
    Eigen::Matrix<double, 9, 1> e;
    e << c.p - repropagated.deltaP(), logQuaternion(c.q.conjugate() * repropagated.deltaQ()),
        c.v - repropagated.deltaV();
    return e.norm();
  };
  const double full = correctionError(1.0), half = correctionError(0.5);
  std::printf("  figure: first-order correction error = %.2e (bias change 0.02 m/s^2, 0.003 rad/s)\n",
              full);
  std::printf("  figure: correction error ratio full / half change = %.2f (threshold 3.5 .. 4.5)\n",
              full / half);
  EXPECT_GT(full / half, 3.5);
  EXPECT_LT(full / half, 4.5);
  EXPECT_LT(full, 1e-4);
}

// Monte Carlo consistency of P. The model (the original's) gives each endpoint of each mid-point
// step an independent noise of std acc_n / gyr_n; a raw sample enters two consecutive steps, so
// the stream this models has per-sample noise of std acc_n / sqrt(2) (same for the gyro). With
// that stream the NEES of [dp, dtheta, dv] must average 9; with a per-sample std of acc_n it
// averages twice that, which is checked too so the stated convention is tested.
double meanNees(double per_sample_scale, int runs, std::mt19937_64* rng) {
  const SmoothTrajectory trajectory = SmoothTrajectory().scaled(2.0, 2.0);
  const ImuNoise noise = configNoise();
  const Eigen::Vector3d ba(0.05, -0.03, 0.08), bg(0.01, -0.02, 0.005);
  const double t0 = 0.0, T = 1.0, rate = 200.0;
  const int steps = static_cast<int>(T * rate);
  const double dt = T / steps;
  std::vector<Eigen::Vector3d> acc(steps + 1), gyr(steps + 1);
  for (int k = 0; k <= steps; ++k) trajectory.imu(t0 + k * dt, kGravity, ba, bg, &acc[k], &gyr[k]);

  ImuPreintegration reference(acc[0], gyr[0], ba, bg, noise, kGravity);
  for (int k = 1; k <= steps; ++k) reference.push(dt, acc[k], gyr[k]);
  const Eigen::Matrix<double, 9, 9> P9 = reference.covariance().topLeftCorner<9, 9>();
  const Eigen::LLT<Eigen::Matrix<double, 9, 9>> P9_llt(P9);

  std::normal_distribution<double> acc_noise(0.0, per_sample_scale * noise.acc_n);
  std::normal_distribution<double> gyr_noise(0.0, per_sample_scale * noise.gyr_n);
  auto noisy = [&](std::normal_distribution<double>& d, const Eigen::Vector3d& v) {
    return Eigen::Vector3d(v.x() + d(*rng), v.y() + d(*rng), v.z() + d(*rng));
  };
  double sum = 0.0;
  for (int run = 0; run < runs; ++run) {
    ImuPreintegration pre(noisy(acc_noise, acc[0]), noisy(gyr_noise, gyr[0]), ba, bg, noise,
                          kGravity);
    for (int k = 1; k <= steps; ++k) pre.push(dt, noisy(acc_noise, acc[k]), noisy(gyr_noise, gyr[k]));
    Eigen::Matrix<double, 9, 1> e;
    e << pre.deltaP() - reference.deltaP(),
        logQuaternion(reference.deltaQ().conjugate() * pre.deltaQ()),
        pre.deltaV() - reference.deltaV();
    sum += e.dot(P9_llt.solve(e));
  }
  return sum / runs;
}

TEST(ImuPreintegration, CovarianceIsConsistent) {
  std::mt19937_64 rng(20180101);
  const int runs = 600;
  const double nees = meanNees(1.0 / std::sqrt(2.0), runs, &rng);
  std::printf("  figure: mean NEES over %d runs (per-sample std = acc_n/sqrt2) = %.3f "
              "(threshold 9 +- 10%%)\n", runs, nees);
  EXPECT_NEAR(nees, 9.0, 0.9);
  const double nees_full = meanNees(1.0, runs, &rng);
  std::printf("  figure: mean NEES over %d runs (per-sample std = acc_n) = %.3f "
              "(threshold 18 +- 10%%)\n", runs, nees_full);
  EXPECT_NEAR(nees_full, 18.0, 1.8);
}

TEST(ImuPreintegration, OneStepAtRestAddsTheNoiseModelsStepVariance) {
  // ImuNoise's per-step variances (what the IMU-rate propagation between solves adds) are the
  // preintegration's own: one 5 ms step at rest, level, from a zero covariance.
  const ImuNoise noise = configNoise();
  const double dt = 0.005;
  ImuPreintegration pre(-kGravity, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                        Eigen::Vector3d::Zero(), noise, kGravity);
  pre.push(dt, -kGravity, Eigen::Vector3d::Zero());
  const auto& P = pre.covariance();
  std::printf("  figure: one step's vertical velocity / attitude variance = %.4e / %.4e "
              "(ImuNoise: %.4e / %.4e, rel. 1e-9)\n",
              P(kOffsetV + 2, kOffsetV + 2), P(kOffsetR, kOffsetR), noise.velocityStepVariance(dt),
              noise.attitudeStepVariance(dt));
  // Vertically exact; horizontally the gyro noise adds a little through the tilt of gravity.
  EXPECT_NEAR(P(kOffsetV + 2, kOffsetV + 2), noise.velocityStepVariance(dt),
              1e-9 * noise.velocityStepVariance(dt));
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_NEAR(P(kOffsetV + axis, kOffsetV + axis), noise.velocityStepVariance(dt),
                1e-5 * noise.velocityStepVariance(dt));
    EXPECT_NEAR(P(kOffsetR + axis, kOffsetR + axis), noise.attitudeStepVariance(dt),
                1e-9 * noise.attitudeStepVariance(dt));
  }
}

TEST(ImuPreintegration, RejectsBadInput) {
  const Eigen::Vector3d z = Eigen::Vector3d::Zero();
  const Eigen::Vector3d nan = Eigen::Vector3d::Constant(std::nan(""));
  ImuPreintegration pre(kGravity, z, z, z, configNoise(), kGravity);
  EXPECT_THROW(pre.push(-0.005, kGravity, z), std::invalid_argument);
  EXPECT_THROW(pre.push(std::nan(""), kGravity, z), std::invalid_argument);
  EXPECT_THROW(pre.push(0.005, nan, z), std::invalid_argument);
  EXPECT_THROW(pre.push(0.005, kGravity, nan), std::invalid_argument);
  EXPECT_EQ(pre.samples().size(), 0u);
  pre.push(0.0, kGravity, z);  // duplicate stamp: accepted, nothing integrated
  EXPECT_EQ(pre.sumDt(), 0.0);
  EXPECT_THROW(ImuPreintegration(nan, z, z, z, configNoise(), kGravity), std::invalid_argument);
  ImuNoise bad = configNoise();
  bad.gyr_w = 0.0;
  EXPECT_THROW(ImuPreintegration(kGravity, z, z, z, bad, kGravity), std::invalid_argument);
  // At rest the deltas are exactly the gravity terms: alpha = g T^2 / 2, beta = g T.
  for (int k = 0; k < 100; ++k) pre.push(0.005, kGravity, z);
  std::printf("  figure: at rest alpha error = %.2e m (threshold 1e-12)\n",
              (pre.deltaP() - 0.5 * kGravity * 0.25).norm());
  EXPECT_LT((pre.deltaP() - 0.5 * kGravity * 0.25).norm(), 1e-12);
  EXPECT_LT((pre.deltaV() - kGravity * 0.5).norm(), 1e-12);
}

// An interval bridged across an IMU gap carries the gap's measured interpolation error: its
// covariance is the model's (bridgedGapError), positive definite even for a single step, and the
// same
// whether the gap is one step or split into several (frames inside the gap).
TEST(ImuPreintegration, BridgedGapWidensCovariance) {
  const Eigen::Vector3d z = Eigen::Vector3d::Zero();
  const double gap = 0.3;
  const BridgedGapError expected = bridgedGapError(gap);

  ImuPreintegration one_step(kGravity, z, z, z, configNoise(), kGravity);
  one_step.push(gap, kGravity, z, gap);
  const Eigen::LLT<ImuPreintegration::Matrix15d> llt(one_step.covariance());
  EXPECT_EQ(llt.info(), Eigen::Success) << "one bridged step: covariance not positive definite";
  ImuPreintegration split(kGravity, z, z, z, configNoise(), kGravity);
  for (int k = 0; k < 3; ++k) split.push(gap / 3, kGravity, z, gap);
  for (const ImuPreintegration* pre : {&one_step, &split}) {
    const auto& P = pre->covariance();
    const double sigma_p = std::sqrt(P(kOffsetP, kOffsetP));
    const double sigma_v = std::sqrt(P(kOffsetV, kOffsetV));
    const double sigma_r = std::sqrt(P(kOffsetR, kOffsetR));
    std::printf("  figure: %s: sigma p %.4f m (model %.4f), v %.4f m/s (model %.4f), "
                "rotation %.4f rad (model %.4f)\n", pre == &split ? "3 steps" : "1 step",
                sigma_p, expected.position, sigma_v, expected.velocity, sigma_r,
                expected.rotation);
    if (pre == &split) {
      // Split, position also collects the earlier steps' velocity error: more conservative,
      // never less.
      EXPECT_GE(sigma_p, 0.98 * expected.position);
      EXPECT_LE(sigma_p, 2.0 * expected.position);
    } else {
      EXPECT_NEAR(sigma_p, expected.position, 0.02 * expected.position);
    }
    EXPECT_NEAR(sigma_v, expected.velocity, 0.02 * expected.velocity);
    EXPECT_NEAR(sigma_r, expected.rotation, 0.02 * expected.rotation);
  }
  // The model saturates: longer gaps carry (practically) no information, never a negative one.
  EXPECT_EQ(bridgedGapError(2 * kBridgedGapModelLimit).rotation,
            bridgedGapError(kBridgedGapModelLimit).rotation);
  EXPECT_THROW(one_step.push(0.005, kGravity, z, -1.0), std::invalid_argument);
}

}  // namespace
}  // namespace vins_estimator
