#include "vins_estimator/initial/rest_start_pose.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

#include "vins_estimator/initial/gravity_aligned_world.h"
#include "vins_estimator/so3.h"
#include "vins_estimator/state_layout.h"

namespace vins_estimator {

void RestStartPoseOptions::validate() const {
  const std::pair<const char*, double> positive[] = {{"accel_bias_sigma", accel_bias_sigma},
                                                     {"velocity_sigma", velocity_sigma},
                                                     {"position_sigma", position_sigma},
                                                     {"yaw_sigma", yaw_sigma}};
  for (const auto& [name, value] : positive) {
    if (!(value > 0.0) || !std::isfinite(value)) {
      throw std::invalid_argument(std::string("RestStartPoseOptions: ") + name +
                                  " must be finite and > 0");
    }
  }
  if (!(min_rest_duration >= 0.0) || !std::isfinite(min_rest_duration)) {
    throw std::invalid_argument("RestStartPoseOptions: min_rest_duration must be finite and >= 0");
  }
  if (!(tilt_window > 0.0) || !std::isfinite(tilt_window)) {
    throw std::invalid_argument("RestStartPoseOptions: tilt_window must be finite and > 0");
  }
  if (!(max_dead_reckoning >= 0.0) || !std::isfinite(max_dead_reckoning)) {
    throw std::invalid_argument("RestStartPoseOptions: max_dead_reckoning must be finite and >= 0");
  }
  if (!(max_prediction >= max_dead_reckoning) || !std::isfinite(max_prediction)) {
    throw std::invalid_argument(
        "RestStartPoseOptions: max_prediction must be finite and >= max_dead_reckoning");
  }
}

RestStartPose::RestStartPose(const Eigen::Vector3d& gravity_world, const ImuNoise& noise,
                             const RestStartPoseOptions& options)
    : gravity_world_(gravity_world),
      noise_(noise),
      options_(options),
      propagator_(gravity_world, ImuPropagator::kDefaultMaxStep, ImuPropagator::kDefaultHistory,
                  noise) {
  options_.validate();
}

void RestStartPose::reset() {
  propagator_.reset();
  recent_.clear();
  previous_frame_time_.reset();
  started_ = false;
  reckoning_ = false;
  pose_.reset();
  covariance_.reset();
  predictions_.clear();
}

const RestStartPose::Prediction* RestStartPose::predictionAt(double timestamp) const {
  for (const Prediction& p : predictions_) {
    if (std::abs(p.timestamp - timestamp) <= 1e-6) return &p;
  }
  return nullptr;
}

RestStartPose::SpecificForce RestStartPose::recentSpecificForce(double from, double to) const {
  SpecificForce out;
  for (const ImuSample& sample : recent_) {
    if (sample.t < from || sample.t > to) continue;
    out.mean += sample.acc;
    ++out.samples;
  }
  if (out.samples > 0) out.mean /= out.samples;
  return out;
}

BodyState RestStartPose::stateAtRest(double timestamp, const SpecificForce& force,
                                     const StandstillDetector& standstill) const {
  const Eigen::Vector3d& f = force.mean;
  BodyState s;
  s.timestamp = timestamp;
  // The first rest defines the world: origin here, yaw zero. A later one (the platform stopped
  // again before vision initialized) keeps the position and heading it was carried to and only
  // levels the attitude, by the smallest rotation (a yaw angle is ill-conditioned when the body
  // x axis is near vertical, as the EuRoC IMU's).
  if (started_) {
    const Eigen::Vector3d up_world = last_.R * f;
    s.R = Eigen::Quaterniond::FromTwoVectors(up_world, Eigen::Vector3d::UnitZ())
              .toRotationMatrix() *
          last_.R;
    s.p = last_.p;
  } else {
    s.R = gravityAlignedRotation(f, Eigen::Matrix3d::Identity());
    s.p.setZero();
  }
  s.v.setZero();
  // Along the specific force the bias shows as a magnitude other than g: that part is known.
  s.ba = (f.norm() - gravity_world_.norm()) * f.normalized();
  s.bg = standstill.meanGyro();
  return s;
}

RestStartPose::Covariance RestStartPose::covarianceAtRest(
    const SpecificForce& force, const StandstillDetector& standstill) const {
  Covariance P = Covariance::Zero();
  const Eigen::Vector3d& f = force.mean;  // the body's up direction times g
  const double f2 = f.squaredNorm();
  // The tilt absorbed the accelerometer bias across the specific force: with the true state
  // R = R_est Exp(dtheta), the specific force at rest reads f = R^T g^w + ba, so the bias' part
  // across f is -[f]x dtheta. Under the bias prior this makes dtheta = [f]x dba / |f|^2, fully
  // correlated with the bias: the dead reckoning after the rest then loses nothing to the
  // ambiguity as long as the body does not rotate. Along f the bias is measured (|f| - g), to the
  // noise of the mean.
  const Eigen::Matrix3d A = skewSymmetric(f) / f2;
  const Eigen::Matrix3d along = f * f.transpose() / f2;
  const double ba_var = options_.accel_bias_sigma * options_.accel_bias_sigma;
  const int span_samples = std::max(standstill.restSampleCount(), 1);
  P.block<3, 3>(kOffsetBa, kOffsetBa) =
      ba_var * (Eigen::Matrix3d::Identity() - along) +
      noise_.acc_n * noise_.acc_n / std::max(force.samples, 1) * along;
  P.block<3, 3>(kOffsetR, kOffsetR) = ba_var * A * A.transpose();
  P.block<3, 3>(kOffsetR, kOffsetBa) = ba_var * A;
  P.block<3, 3>(kOffsetBa, kOffsetR) = ba_var * A.transpose();
  // Yaw: the rotation about the up direction, which A leaves out.
  P.block<3, 3>(kOffsetR, kOffsetR) += options_.yaw_sigma * options_.yaw_sigma * along;
  P.block<3, 3>(kOffsetP, kOffsetP) =
      options_.position_sigma * options_.position_sigma * Eigen::Matrix3d::Identity();
  P.block<3, 3>(kOffsetV, kOffsetV) =
      options_.velocity_sigma * options_.velocity_sigma * Eigen::Matrix3d::Identity();
  // The mean rate of n samples, each with the gyro noise.
  const double bg_sigma = noise_.gyr_n / std::sqrt(span_samples);
  P.block<3, 3>(kOffsetBg, kOffsetBg) = bg_sigma * bg_sigma * Eigen::Matrix3d::Identity();
  return P;
}

void RestStartPose::addFrame(double timestamp, const std::vector<ImuSample>& imu,
                             const StandstillDetector& standstill) {
  // Time went back: a new stream.
  if (previous_frame_time_ && timestamp < *previous_frame_time_) reset();
  // A gap in the IMU stream, bridged by interpolating its ends, says nothing of what the platform
  // did meanwhile: neither the dead reckoning nor the tilt may use it (left out, the propagator
  // sees the gap and drops its state), and the rest cannot be trusted across it.
  bool bridged = false;
  for (const ImuSample& sample : imu) {
    if (sample.bridged_gap > 0.0) {
      bridged = true;
      continue;
    }
    propagator_.addImu(sample);
    const bool usable = std::isfinite(sample.t) && sample.acc.allFinite();
    if (usable && (recent_.empty() || sample.t > recent_.back().t)) recent_.push_back(sample);
  }
  if (bridged) reckoning_ = false;
  while (!recent_.empty() && recent_.front().t < timestamp - options_.tilt_window - 1.0) {
    recent_.pop_front();
  }
  double position_variance = std::numeric_limits<double>::infinity();
  std::optional<Covariance> covariance;
  const bool at_rest = !bridged && standstill.atRest() &&
                       standstill.restDuration() >= options_.min_rest_duration;
  // Up to the previous frame: the newest interval may already hold the first motion, which the
  // detector sees only a frame later.
  const double tilt_end = previous_frame_time_.value_or(timestamp);
  const SpecificForce f =
      at_rest ? recentSpecificForce(
                    std::max(standstill.restStartTime(), tilt_end - options_.tilt_window), tilt_end)
              : SpecificForce();
  previous_frame_time_ = timestamp;
  if (at_rest && f.samples > 0 && f.mean.norm() > 0.0) {
    last_ = stateAtRest(timestamp, f, standstill);
    started_ = true;
    reckoning_ = true;
    rest_end_ = timestamp;
    covariance = covarianceAtRest(f, standstill);
    propagator_.rebase(last_, covariance);
  } else if (!started_) {
    return;
  } else if (reckoning_ && propagator_.hasState() &&
             timestamp - rest_end_ <= options_.max_prediction) {
    last_ = propagator_.state();
    last_.timestamp = timestamp;
    covariance = propagator_.covariance();
  } else {
    // Hold the last position: a longer IMU-only prediction drifts further than the platform
    // moves while vision initializes. The attitude keeps following the gyro, which stays good
    // far longer.
    reckoning_ = false;
    if (propagator_.hasState()) last_.R = propagator_.state().R;
    last_.timestamp = timestamp;
    last_.v.setZero();
  }
  if (reckoning_ && covariance) {
    position_variance = covariance->block<3, 3>(kOffsetP, kOffsetP).trace() / 3.0;
  }
  const bool publish = reckoning_ && timestamp - rest_end_ <= options_.max_dead_reckoning;
  pose_ = publish ? std::optional<BodyState>(last_) : std::nullopt;
  covariance_ = publish ? covariance : std::nullopt;
  predictions_.push_back(Prediction{timestamp, last_, position_variance});
  if (predictions_.size() > kPredictions) predictions_.pop_front();
}

}  // namespace vins_estimator
