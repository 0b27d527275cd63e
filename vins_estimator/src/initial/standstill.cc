#include "vins_estimator/initial/standstill.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace vins_estimator {

void StandstillOptions::validate() const {
  const auto positive = [](double x) { return std::isfinite(x) && x > 0.0; };
  if (!positive(max_feature_motion_px) || !positive(max_accel_change) ||
      !positive(max_gyro_change) || !(min_duration >= 0.0) || min_tracked_features < 1) {
    throw std::invalid_argument(
        "StandstillOptions: thresholds must be finite and > 0, min_tracked_features >= 1");
  }
}

StandstillDetector::StandstillDetector(const StandstillOptions& options) : options_(options) {
  options_.validate();
}

void StandstillDetector::reset() {
  at_rest_ = false;
  has_frame_ = false;
  reference_pixels_.clear();
  accel_sum_.setZero();
  gyro_sum_.setZero();
  sample_count_ = 0;
  reason_.clear();
}

void StandstillDetector::startSpan(double timestamp, const std::vector<FeaturePoint>& points) {
  at_rest_ = false;
  rest_start_time_ = timestamp;
  reference_pixels_.clear();
  for (const FeaturePoint& p : points) reference_pixels_[p.id] = p.pixel;
  accel_sum_.setZero();
  gyro_sum_.setZero();
  sample_count_ = 0;
}

void StandstillDetector::addFrame(double timestamp, const std::vector<ImuSample>& imu,
                                  const std::vector<FeaturePoint>& points) {
  newest_time_ = timestamp;
  if (!has_frame_) {
    has_frame_ = true;
    reason_ = "first frame";
    startSpan(timestamp, points);
    return;
  }
  // The first sample is the previous interval's last (interpolated at the previous frame).
  if (imu.size() < 2) {
    reason_ = "no IMU samples since the previous frame";
    startSpan(timestamp, points);
    return;
  }
  std::vector<double> motion;
  motion.reserve(points.size());
  for (const FeaturePoint& p : points) {
    const auto found = reference_pixels_.find(p.id);
    if (found != reference_pixels_.end()) motion.push_back((p.pixel - found->second).norm());
  }
  std::ostringstream why;
  if (static_cast<int>(motion.size()) < options_.min_tracked_features) {
    why << motion.size() << " features tracked since the rest began (< "
        << options_.min_tracked_features << ")";
  } else {
    std::nth_element(motion.begin(), motion.begin() + motion.size() / 2, motion.end());
    const double median = motion[motion.size() / 2];
    if (median > options_.max_feature_motion_px) {
      why << "features moved " << median << " px";
    }
  }
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();
  for (size_t k = 1; k < imu.size(); ++k) {
    accel += imu[k].acc;
    gyro += imu[k].gyr;
  }
  const int count = static_cast<int>(imu.size()) - 1;
  if (why.str().empty() && sample_count_ > 0) {
    const double accel_change = (accel / count - meanAccel()).norm();
    const double gyro_change = (gyro / count - meanGyro()).norm();
    if (accel_change > options_.max_accel_change) {
      why << "specific force changed by " << accel_change << " m/s^2";
    } else if (gyro_change > options_.max_gyro_change) {
      why << "rate changed by " << gyro_change << " rad/s";
    }
  }
  reason_ = why.str();
  if (!reason_.empty()) {
    startSpan(timestamp, points);
    return;
  }
  accel_sum_ += accel;
  gyro_sum_ += gyro;
  sample_count_ += count;
  at_rest_ = timestamp - rest_start_time_ >= options_.min_duration - 1e-9;
  if (!at_rest_) reason_ = "at rest for less than " + std::to_string(options_.min_duration) + " s";
}

}  // namespace vins_estimator
