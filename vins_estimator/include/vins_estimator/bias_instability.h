// How fast the IMU biases really wander, measured from the estimator's own bias estimates.
//
// The config's bias random walk (acc_w, gyr_w) is a datasheet figure; in flight a real IMU's
// biases can wander several times faster (temperature, vibration: the EuRoC V1_01 ground truth's
// biases move 1.6-2.7x faster than the ADIS16448 datasheet), and an estimator that believes them
// steadier than they are lets a wrong bias bend the trajectory. The increments of an estimated
// bias over a lag L have, per axis, the variance q L + 2 s^2: q the walk's variance rate, s the
// estimate's own error (correlated over the window's span, much less than L). The difference of
// two lags cancels s:
//     q = (D(L2) - D(L1)) / (L2 - L1),   D(L) = mean |b(t + L) - b(t)|^2 / 3.
// The walk's standard deviation is then scaled by sqrt(q / q_config), never below 1 (a slower
// wander than the datasheet's is estimation noise, not a better IMU) and at most max_scale.
#pragma once

#include <Eigen/Core>
#include <deque>
#include <optional>

namespace vins_estimator {

struct BiasInstabilityOptions {
  double short_lag = 5.0;      // s: beyond the window's span (its estimates' own correlation)
  double long_lag = 20.0;      // s
  double history = 120.0;      // s of estimates kept: the measure follows a change within it
  double min_span = 40.0;      // s of estimates before the first measure
  double max_scale = 4.0;      // of the configured walk's standard deviation
  double pair_tolerance = 0.2; // s: how far from t + L the paired estimate may be

  void validate() const;  // throws std::invalid_argument naming the bad field
};

struct BiasInstabilityEstimate {
  double accel_variance_rate = 0.0;  // q per axis, (m/s^2)^2 / s
  double gyro_variance_rate = 0.0;   // (rad/s)^2 / s
  double span = 0.0;                 // s of estimates it was measured over
};

class BiasInstabilityMonitor {
 public:
  explicit BiasInstabilityMonitor(const BiasInstabilityOptions& options = BiasInstabilityOptions());

  // One bias estimate at time t (s). A non-finite one is ignored; a time not after the last one
  // starts the history again (a clock jump: the lags would pair the wrong estimates).
  void add(double t, const Eigen::Vector3d& accel_bias, const Eigen::Vector3d& gyro_bias);
  // Nothing until min_span s of estimates are kept.
  std::optional<BiasInstabilityEstimate> estimate() const;
  void clear() { samples_.clear(); }

  // The factor on the configured walk's standard deviation: sqrt(measured / configured rate),
  // within [1, max_scale].
  double walkScale(double measured_rate, double configured_rate) const;

 private:
  struct Sample {
    double t;
    Eigen::Vector3d accel_bias, gyro_bias;
  };
  // D(L) of both biases; false when no pair is found.
  bool meanSquaredIncrement(double lag, double* accel, double* gyro) const;

  BiasInstabilityOptions options_;
  std::deque<Sample> samples_;
};

}  // namespace vins_estimator
