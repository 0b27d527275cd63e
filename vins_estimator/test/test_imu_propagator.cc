// ImuPropagator: mid-point propagation against an analytic motion, rebasing on new states with
// buffered samples, and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include <Eigen/Eigenvalues>

#include "vins_estimator/imu_propagator.h"
#include "vins_estimator/so3.h"

namespace vins_estimator {
namespace {

const Eigen::Vector3d kGravity(0.0, 0.0, 9.81);

// Constant world acceleration and constant body rate: the accelerometer then reads a rotating
// specific force, yet mid-point integration with the exact SO(3) exponential is exact at the
// samples (the world acceleration it averages is constant), so any error above rounding is a bug.
struct AnalyticMotion {
  double t0 = 100.0;
  Eigen::Vector3d p0{1.0, -2.0, 0.5};
  Eigen::Vector3d v0{0.3, 0.2, -0.1};
  Eigen::Vector3d acc_world{0.7, -0.4, 0.25};
  Eigen::Quaterniond q0{Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 1, 0).normalized())};
  Eigen::Vector3d rate{0.3, -0.5, 0.8};  // body frame, rad/s
  Eigen::Vector3d ba{0.05, -0.03, 0.08};
  Eigen::Vector3d bg{0.01, 0.02, -0.015};

  BodyState stateAt(double t) const {
    const double tau = t - t0;
    BodyState s;
    s.timestamp = t;
    s.R = (q0 * expQuaternion(rate * tau)).toRotationMatrix();
    s.p = p0 + v0 * tau + 0.5 * acc_world * tau * tau;
    s.v = v0 + acc_world * tau;
    s.ba = ba;
    s.bg = bg;
    return s;
  }
  ImuSample sampleAt(double t) const {
    const BodyState s = stateAt(t);
    ImuSample m;
    m.t = t;
    m.acc = s.R.transpose() * (acc_world + kGravity) + ba;
    m.gyr = rate + bg;
    return m;
  }
};

struct PoseError {
  double position = 0.0, velocity = 0.0, rotation = 0.0;
  double max() const { return std::max({position, velocity, rotation}); }
};

PoseError compare(const BodyState& a, const BodyState& b) {
  PoseError e;
  e.position = (a.p - b.p).norm();
  e.velocity = (a.v - b.v).norm();
  e.rotation = logQuaternion(a.orientation().conjugate() * b.orientation()).norm();
  return e;
}

constexpr double kDt = 0.005;  // 200 Hz

TEST(ImuPropagator, MatchesAnalyticMotion) {
  const AnalyticMotion motion;
  ImuPropagator propagator(kGravity);
  propagator.addImu(motion.sampleAt(motion.t0));
  ASSERT_TRUE(propagator.rebase(motion.stateAt(motion.t0)));
  PoseError worst;
  for (int k = 1; k <= 400; ++k) {
    const double t = motion.t0 + k * kDt;
    ASSERT_TRUE(propagator.addImu(motion.sampleAt(t)));
    ASSERT_TRUE(propagator.hasState());
    EXPECT_DOUBLE_EQ(propagator.state().timestamp, t);
    const PoseError e = compare(propagator.state(), motion.stateAt(t));
    worst.position = std::max(worst.position, e.position);
    worst.velocity = std::max(worst.velocity, e.velocity);
    worst.rotation = std::max(worst.rotation, e.rotation);
  }
  std::printf("  figure: propagated max error over 2 s: position %.2e m, velocity %.2e m/s, "
              "rotation %.2e rad (threshold 1e-6)\n",
              worst.position, worst.velocity, worst.rotation);
  EXPECT_LE(worst.max(), 1e-6);
  const Eigen::Vector3d rate_error = propagator.angularVelocity() - motion.rate;
  EXPECT_LE(rate_error.norm(), 1e-12) << "the angular rate is bias-corrected";
}

TEST(ImuPropagator, RebaseRepropagatesBufferedSamples) {
  const AnalyticMotion motion;
  ImuPropagator propagator(kGravity);
  // Samples arrive before the optimized state of their frame (the estimator lags the IMU).
  for (int k = 0; k <= 200; ++k) {
    EXPECT_FALSE(propagator.addImu(motion.sampleAt(motion.t0 + k * kDt)));
  }
  EXPECT_FALSE(propagator.hasState());
  const double t_end = motion.t0 + 200 * kDt;

  ASSERT_TRUE(propagator.rebase(motion.stateAt(motion.t0 + 100 * kDt)));
  const PoseError first = compare(propagator.state(), motion.stateAt(t_end));
  EXPECT_DOUBLE_EQ(propagator.state().timestamp, t_end);

  // A newer state replaces the propagation; the samples before it are no longer kept.
  ASSERT_TRUE(propagator.rebase(motion.stateAt(motion.t0 + 150 * kDt)));
  const PoseError second = compare(propagator.state(), motion.stateAt(t_end));
  EXPECT_LE(propagator.bufferedSamples(), 52u);

  // And new samples continue from there.
  ASSERT_TRUE(propagator.addImu(motion.sampleAt(t_end + kDt)));
  const PoseError third = compare(propagator.state(), motion.stateAt(t_end + kDt));
  const double worst = std::max({first.max(), second.max(), third.max()});
  std::printf("  figure: re-propagated max error after rebase = %.2e (threshold 1e-6)\n", worst);
  EXPECT_LE(worst, 1e-6);
}

TEST(ImuPropagator, RebaseBetweenSamplesInterpolatesTheMeasurement) {
  // Without rotation the accelerometer reading is constant along the motion, so interpolating
  // it at the state's time is exact and the result must match to rounding.
  AnalyticMotion motion;
  motion.rate.setZero();
  ImuPropagator propagator(kGravity);
  for (int k = 0; k <= 40; ++k) propagator.addImu(motion.sampleAt(motion.t0 + k * kDt));
  const double t_state = motion.t0 + 10.37 * kDt;
  ASSERT_TRUE(propagator.rebase(motion.stateAt(t_state)));
  const PoseError e = compare(propagator.state(), motion.stateAt(motion.t0 + 40 * kDt));
  std::printf("  figure: off-sample rebase max error = %.2e (threshold 1e-9)\n", e.max());
  EXPECT_LE(e.max(), 1e-9);
}

TEST(ImuPropagator, RestingImuStaysPut) {
  // Sign check of the gravity convention: at rest the accelerometer reads +g on the up axis.
  ImuPropagator propagator(kGravity);
  BodyState rest;
  rest.timestamp = 0.0;
  rest.R = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()).toRotationMatrix();
  ImuSample m;
  m.acc = rest.R.transpose() * kGravity;
  propagator.addImu(m);
  propagator.rebase(rest);
  for (int k = 1; k <= 200; ++k) {
    m.t = k * kDt;
    propagator.addImu(m);
  }
  const double drift = propagator.state().p.norm();
  std::printf("  figure: drift of a resting IMU over 1 s = %.2e m (threshold 1e-9)\n", drift);
  EXPECT_LE(drift, 1e-9);
}

TEST(ImuPropagator, CovarianceGrowsWithTheImuNoise) {
  // At rest, level, from a zero covariance: over N steps of dt the attitude variance is
  // N / 2 (gyr_n dt)^2 exactly (the mid-point model's per-step variance, as the
  // preintegration's; no rate, no gyro-bias variance yet beyond its own walk's tiny share), the
  // vertical velocity's N / 2 (acc_n dt)^2 (tilt errors move only the horizontal), and the
  // position's grows from the velocity's; without a covariance or noise nothing is given.
  ImuNoise noise;
  noise.acc_n = 0.08;
  noise.gyr_n = 0.004;
  noise.acc_w = 1e-9;
  noise.gyr_w = 1e-9;
  ImuPropagator propagator(kGravity, ImuPropagator::kDefaultMaxStep,
                           ImuPropagator::kDefaultHistory, noise);
  BodyState rest;
  ImuSample m;
  m.acc = kGravity;
  propagator.addImu(m);
  propagator.rebase(rest);
  EXPECT_FALSE(propagator.covariance());  // no covariance given
  propagator.rebase(rest, ImuPropagator::Covariance::Zero());
  constexpr int kSteps = 20;  // 0.1 s, a frame interval
  for (int k = 1; k <= kSteps; ++k) {
    m.t = k * kDt;
    propagator.addImu(m);
  }
  ASSERT_TRUE(propagator.covariance());
  const ImuPropagator::Covariance& P = *propagator.covariance();
  const double attitude = 0.5 * kSteps * std::pow(noise.gyr_n * kDt, 2);
  const double vertical = 0.5 * kSteps * std::pow(noise.acc_n * kDt, 2);
  std::printf("  figure: attitude / vertical velocity variance after 0.1 s = %.3e / %.3e "
              "(expected %.3e / %.3e, rel. 1e-6)\n",
              P(kOffsetR, kOffsetR), P(kOffsetV + 2, kOffsetV + 2), attitude, vertical);
  EXPECT_NEAR(P(kOffsetR, kOffsetR), attitude, 1e-6 * attitude);
  EXPECT_NEAR(P(kOffsetV + 2, kOffsetV + 2), vertical, 1e-6 * vertical);
  // Tilt errors leak gravity into the horizontal velocity: more there than vertically.
  EXPECT_GT(P(kOffsetV, kOffsetV), vertical);
  EXPECT_GT(P(kOffsetP + 2, kOffsetP + 2), 0.0);
  EXPECT_LT(P(kOffsetP + 2, kOffsetP + 2), vertical * 0.1 * 0.1);  // < var(v) t^2
  EXPECT_LT((P - P.transpose()).cwiseAbs().maxCoeff(), 1e-18);
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<ImuPropagator::Covariance>(P).eigenvalues().minCoeff(),
            -1e-18);

  ImuPropagator without_noise(kGravity);
  without_noise.addImu(m);
  without_noise.rebase(rest, ImuPropagator::Covariance::Identity());
  EXPECT_FALSE(without_noise.covariance());
}

TEST(ImuPropagator, BadInputIsIgnored) {
  const AnalyticMotion motion;
  ImuPropagator propagator(kGravity);
  propagator.addImu(motion.sampleAt(motion.t0));
  ASSERT_TRUE(propagator.rebase(motion.stateAt(motion.t0)));
  ASSERT_TRUE(propagator.addImu(motion.sampleAt(motion.t0 + kDt)));

  ImuSample nan_sample = motion.sampleAt(motion.t0 + 2 * kDt);
  nan_sample.acc.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(propagator.addImu(nan_sample));
  EXPECT_FALSE(propagator.addImu(motion.sampleAt(motion.t0 + kDt))) << "duplicate";
  EXPECT_FALSE(propagator.addImu(motion.sampleAt(motion.t0))) << "older";
  ASSERT_TRUE(propagator.hasState());
  EXPECT_TRUE(propagator.state().p.allFinite());

  // A state older than the current base is stale: ignored.
  EXPECT_FALSE(propagator.rebase(motion.stateAt(motion.t0 - 1.0)));
  BodyState broken = motion.stateAt(motion.t0 + kDt);
  broken.p.y() = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(propagator.rebase(broken));

  // A gap longer than the step limit cannot be integrated: no output until the next state.
  EXPECT_FALSE(propagator.addImu(motion.sampleAt(motion.t0 + 1.0)));
  EXPECT_FALSE(propagator.hasState());
  ASSERT_TRUE(propagator.rebase(motion.stateAt(motion.t0 + 1.0)));
  ASSERT_TRUE(propagator.addImu(motion.sampleAt(motion.t0 + 1.0 + kDt)));
  const PoseError e = compare(propagator.state(), motion.stateAt(motion.t0 + 1.0 + kDt));
  EXPECT_LE(e.max(), 1e-9);

  propagator.reset();
  EXPECT_FALSE(propagator.hasState());
  EXPECT_EQ(propagator.bufferedSamples(), 0u);
}

TEST(ImuPropagator, BufferStaysBoundedWithoutStates) {
  const AnalyticMotion motion;
  ImuPropagator propagator(kGravity);
  for (int k = 0; k < 4000; ++k) propagator.addImu(motion.sampleAt(motion.t0 + k * kDt));
  std::printf("  figure: samples buffered after 20 s without a state = %zu (threshold 402)\n",
              propagator.bufferedSamples());
  EXPECT_LE(propagator.bufferedSamples(), 402u);
}

}  // namespace
}  // namespace vins_estimator
