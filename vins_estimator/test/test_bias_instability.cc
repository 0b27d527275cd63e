// BiasInstabilityMonitor: the walk's variance rate from bias estimates that wander as a random
// walk and carry an estimation error of their own; the error must cancel, the walk must not.
#include "vins_estimator/bias_instability.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>

namespace vins_estimator {
namespace {

// Bias estimates at 10 Hz over `duration` s: a random walk of variance rate `accel_rate` /
// `gyro_rate` per axis, plus a white estimation error of `accel_error` / `gyro_error` per axis.
BiasInstabilityMonitor simulated(double duration, double accel_rate, double gyro_rate,
                                 double accel_error, double gyro_error, unsigned seed,
                                 const BiasInstabilityOptions& options = {}) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const auto vector = [&](double sigma) {
    return Eigen::Vector3d(sigma * normal(rng), sigma * normal(rng), sigma * normal(rng));
  };
  BiasInstabilityMonitor monitor(options);
  const double dt = 0.1;
  Eigen::Vector3d accel(0.05, -0.02, 0.1), gyro(0.002, 0.02, 0.07);
  for (double t = 1000.0; t < 1000.0 + duration; t += dt) {
    accel += vector(std::sqrt(accel_rate * dt));
    gyro += vector(std::sqrt(gyro_rate * dt));
    monitor.add(t, accel + vector(accel_error), gyro + vector(gyro_error));
  }
  return monitor;
}

// The configured walk of config/euroc/euroc_config.yaml at 200 Hz: w^2 dt per second.
constexpr double kAccelRate = 0.042 * 0.042 * 0.005;
constexpr double kGyroRate = 2.7e-4 * 2.7e-4 * 0.005;

TEST(BiasInstability, MeasuresTheWalkThroughTheEstimationError) {
  // Estimation errors well above what the walk adds over the short lag (0.01 m/s^2 against
  // 0.0066; 1e-4 rad/s against 4e-5): a plain increment variance would be mostly error.
  for (const double factor : {1.0, 9.0}) {
    double accel_ratio = 0.0, gyro_ratio = 0.0;
    const int seeds = 16;
    for (unsigned seed = 1; seed <= static_cast<unsigned>(seeds); ++seed) {
      const BiasInstabilityMonitor monitor = simulated(
          120.0, factor * kAccelRate, factor * kGyroRate, 0.01, 1e-4, seed);
      const std::optional<BiasInstabilityEstimate> e = monitor.estimate();
      ASSERT_TRUE(e.has_value());
      EXPECT_GT(e->span, 119.0);
      accel_ratio += e->accel_variance_rate / kAccelRate / seeds;
      gyro_ratio += e->gyro_variance_rate / kGyroRate / seeds;
    }
    std::printf("  figure: walk %.0fx the configured variance: measured %.2fx (accelerometer), "
                "%.2fx (gyroscope), mean of 16 (threshold within 30 %%)\n",
                factor, accel_ratio, gyro_ratio);
    EXPECT_NEAR(accel_ratio, factor, 0.3 * factor);
    EXPECT_NEAR(gyro_ratio, factor, 0.3 * factor);
  }
}

TEST(BiasInstability, ScalesTheWalkOnlyUpAndWithinItsBound) {
  const BiasInstabilityMonitor steady = simulated(120.0, 0.0, 0.0, 0.01, 1e-4, 3);
  const std::optional<BiasInstabilityEstimate> none = steady.estimate();
  ASSERT_TRUE(none.has_value());
  // Estimation error alone is no walk: the configured one stays.
  EXPECT_DOUBLE_EQ(steady.walkScale(none->accel_variance_rate, kAccelRate), 1.0);
  EXPECT_DOUBLE_EQ(steady.walkScale(none->gyro_variance_rate, kGyroRate), 1.0);

  const BiasInstabilityMonitor wandering = simulated(120.0, 9.0 * kAccelRate, 9.0 * kGyroRate,
                                                     0.01, 1e-4, 4);
  const std::optional<BiasInstabilityEstimate> e = wandering.estimate();
  ASSERT_TRUE(e.has_value());
  const double accel_scale = wandering.walkScale(e->accel_variance_rate, kAccelRate);
  std::printf("  figure: a walk of 3x the configured standard deviation is scaled %.2fx\n",
              accel_scale);
  EXPECT_GT(accel_scale, 2.0);
  EXPECT_LT(accel_scale, 4.0);
  EXPECT_DOUBLE_EQ(wandering.walkScale(100.0 * kAccelRate, kAccelRate), 4.0);  // max_scale
  EXPECT_DOUBLE_EQ(wandering.walkScale(std::nan(""), kAccelRate), 1.0);
  EXPECT_DOUBLE_EQ(wandering.walkScale(kAccelRate, 0.0), 1.0);
}

TEST(BiasInstability, WaitsForItsSpanAndRestartsOnAClockJump) {
  EXPECT_FALSE(simulated(30.0, kAccelRate, kGyroRate, 0.01, 1e-4, 5).estimate().has_value());
  EXPECT_TRUE(simulated(45.0, kAccelRate, kGyroRate, 0.01, 1e-4, 5).estimate().has_value());

  BiasInstabilityMonitor monitor = simulated(60.0, kAccelRate, kGyroRate, 0.01, 1e-4, 6);
  ASSERT_TRUE(monitor.estimate().has_value());
  monitor.add(10.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());  // back in time
  EXPECT_FALSE(monitor.estimate().has_value());
  monitor.add(11.0, Eigen::Vector3d::Constant(std::nan("")), Eigen::Vector3d::Zero());  // ignored
  monitor.clear();
  EXPECT_FALSE(monitor.estimate().has_value());

  // The history is bounded: a wander that stopped long ago is forgotten.
  BiasInstabilityOptions options;
  options.history = 60.0;
  BiasInstabilityMonitor recent(options);
  for (double t = 0.0; t < 200.0; t += 0.1) {
    const double walk = t < 100.0 ? 0.5 * std::sin(t) : 0.0;  // fast early, then still
    recent.add(t, Eigen::Vector3d::Constant(walk), Eigen::Vector3d::Zero());
  }
  const std::optional<BiasInstabilityEstimate> e = recent.estimate();
  ASSERT_TRUE(e.has_value());
  EXPECT_LE(e->span, 60.0);
  EXPECT_DOUBLE_EQ(e->accel_variance_rate, 0.0);
}

TEST(BiasInstability, RejectsBadOptions) {
  BiasInstabilityOptions o;
  o.long_lag = o.short_lag;
  EXPECT_THROW(BiasInstabilityMonitor{o}, std::invalid_argument);
  o = BiasInstabilityOptions();
  o.min_span = o.history + 1.0;
  EXPECT_THROW(BiasInstabilityMonitor{o}, std::invalid_argument);
  o = BiasInstabilityOptions();
  o.max_scale = 0.5;
  EXPECT_THROW(BiasInstabilityMonitor{o}, std::invalid_argument);
  o = BiasInstabilityOptions();
  o.pair_tolerance = 0.0;
  EXPECT_THROW(BiasInstabilityMonitor{o}, std::invalid_argument);
}

}  // namespace
}  // namespace vins_estimator
