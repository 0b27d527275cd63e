#include "vins_estimator/bias_instability.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace vins_estimator {

void BiasInstabilityOptions::validate() const {
  const auto require = [](bool ok, const std::string& message) {
    if (!ok) throw std::invalid_argument("BiasInstabilityOptions: " + message);
  };
  require(std::isfinite(short_lag) && short_lag > 0.0, "short_lag must be finite and > 0");
  require(std::isfinite(long_lag) && long_lag > short_lag, "long_lag must be > short_lag");
  require(std::isfinite(history) && history > long_lag, "history must be > long_lag");
  require(std::isfinite(min_span) && min_span > long_lag && min_span <= history,
          "min_span must be in (long_lag, history]");
  require(std::isfinite(max_scale) && max_scale >= 1.0, "max_scale must be >= 1");
  require(std::isfinite(pair_tolerance) && pair_tolerance > 0.0 && pair_tolerance < short_lag,
          "pair_tolerance must be in (0, short_lag)");
}

BiasInstabilityMonitor::BiasInstabilityMonitor(const BiasInstabilityOptions& options)
    : options_(options) {
  options_.validate();
}

void BiasInstabilityMonitor::add(double t, const Eigen::Vector3d& accel_bias,
                                 const Eigen::Vector3d& gyro_bias) {
  if (!std::isfinite(t) || !accel_bias.allFinite() || !gyro_bias.allFinite()) return;
  if (!samples_.empty() && !(t > samples_.back().t)) samples_.clear();
  samples_.push_back(Sample{t, accel_bias, gyro_bias});
  while (samples_.back().t - samples_.front().t > options_.history) samples_.pop_front();
}

bool BiasInstabilityMonitor::meanSquaredIncrement(double lag, double* accel, double* gyro) const {
  double accel_sum = 0.0, gyro_sum = 0.0;
  int pairs = 0;
  size_t j = 0;
  for (size_t i = 0; i < samples_.size(); ++i) {
    const double target = samples_[i].t + lag;
    // The first estimate at or after the target (the stamps increase, so j only moves on).
    j = std::max(j, i + 1);
    while (j < samples_.size() && samples_[j].t < target) ++j;
    if (j == samples_.size()) break;
    if (samples_[j].t - target > options_.pair_tolerance) continue;
    accel_sum += (samples_[j].accel_bias - samples_[i].accel_bias).squaredNorm();
    gyro_sum += (samples_[j].gyro_bias - samples_[i].gyro_bias).squaredNorm();
    ++pairs;
  }
  if (pairs == 0) return false;
  *accel = accel_sum / (3.0 * pairs);
  *gyro = gyro_sum / (3.0 * pairs);
  return true;
}

std::optional<BiasInstabilityEstimate> BiasInstabilityMonitor::estimate() const {
  if (samples_.size() < 2) return std::nullopt;
  const double span = samples_.back().t - samples_.front().t;
  if (span < options_.min_span) return std::nullopt;
  double accel_short = 0.0, gyro_short = 0.0, accel_long = 0.0, gyro_long = 0.0;
  if (!meanSquaredIncrement(options_.short_lag, &accel_short, &gyro_short) ||
      !meanSquaredIncrement(options_.long_lag, &accel_long, &gyro_long)) {
    return std::nullopt;
  }
  const double lag_difference = options_.long_lag - options_.short_lag;
  BiasInstabilityEstimate e;
  e.accel_variance_rate = std::max(0.0, (accel_long - accel_short) / lag_difference);
  e.gyro_variance_rate = std::max(0.0, (gyro_long - gyro_short) / lag_difference);
  e.span = span;
  return e;
}

double BiasInstabilityMonitor::walkScale(double measured_rate, double configured_rate) const {
  if (!(configured_rate > 0.0) || !std::isfinite(measured_rate)) return 1.0;
  return std::clamp(std::sqrt(std::max(0.0, measured_rate) / configured_rate), 1.0,
                    options_.max_scale);
}

}  // namespace vins_estimator
