#include "vins_estimator/imu_propagator.h"

#include <cmath>

#include "vins_estimator/measurement_buffer.h"  // interpolate()
#include "vins_estimator/so3.h"

namespace vins_estimator {

ImuPropagator::ImuPropagator(const Eigen::Vector3d& gravity_world, double max_step,
                             double history, const std::optional<ImuNoise>& noise)
    : gravity_world_(gravity_world), max_step_(max_step), history_(history), noise_(noise) {
  if (noise_) noise_->validate();
}

void ImuPropagator::reset() {
  samples_.clear();
  has_state_ = false;
  has_base_ = false;
  last_integrated_.reset();
  angular_velocity_.setZero();
  covariance_.reset();
}

bool ImuPropagator::addImu(const ImuSample& sample) {
  if (!std::isfinite(sample.t) || !sample.acc.allFinite() || !sample.gyr.allFinite()) return false;
  if (!samples_.empty() && sample.t <= samples_.back().t) return false;
  samples_.push_back(sample);
  bool advanced = false;
  if (has_state_ && sample.t > state_.timestamp) {
    // Without a measurement at the base time (no sample had arrived), hold this one back to it.
    ImuSample from = last_integrated_ ? *last_integrated_ : sample;
    from.t = state_.timestamp;
    advanced = integrate(from, sample);
  }
  trimSamples();
  return advanced;
}

bool ImuPropagator::rebase(const BodyState& state, const std::optional<Covariance>& covariance) {
  if (!std::isfinite(state.timestamp) || !state.p.allFinite() || !state.v.allFinite() ||
      !state.R.allFinite()) {
    return false;
  }
  if (has_base_ && state.timestamp < base_time_) return false;
  has_base_ = true;
  base_time_ = state.timestamp;
  state_ = state;
  orientation_ = state.orientation();
  has_state_ = true;
  angular_velocity_.setZero();
  covariance_.reset();
  if (noise_ && covariance && covariance->allFinite()) covariance_ = *covariance;

  // The measurement at the state's time: interpolated between its neighbours, or the nearest
  // sample held when the state lies outside the buffered span.
  size_t first_newer = 0;
  while (first_newer < samples_.size() && samples_[first_newer].t <= state.timestamp) {
    ++first_newer;
  }
  last_integrated_.reset();
  if (first_newer > 0 && first_newer < samples_.size()) {
    last_integrated_ = interpolate(samples_[first_newer - 1], samples_[first_newer],
                                   state.timestamp);
  } else if (first_newer > 0) {
    last_integrated_ = samples_[first_newer - 1];
  } else if (!samples_.empty()) {
    last_integrated_ = samples_.front();
  }
  if (last_integrated_) {
    last_integrated_->t = state.timestamp;
    angular_velocity_ = last_integrated_->gyr - state_.bg;
  }
  for (size_t i = first_newer; i < samples_.size() && has_state_; ++i) {
    integrate(*last_integrated_, samples_[i]);
  }
  trimSamples();
  return true;
}

bool ImuPropagator::integrate(const ImuSample& from, const ImuSample& to) {
  const double dt = to.t - from.t;
  if (dt > max_step_) {
    // The IMU cannot bridge the gap: no output until the estimator has a new state.
    has_state_ = false;
    return false;
  }
  if (covariance_) propagateCovariance(to.acc - state_.ba, 0.5 * (from.gyr + to.gyr) - state_.bg, dt);
  const Eigen::Quaterniond q0 = orientation_;
  const Eigen::Vector3d acc_world_0 = q0 * (from.acc - state_.ba) - gravity_world_;
  const Eigen::Vector3d mid_rate = 0.5 * (from.gyr + to.gyr) - state_.bg;
  orientation_ = (q0 * expQuaternion(mid_rate * dt)).normalized();
  state_.R = orientation_.toRotationMatrix();
  const Eigen::Vector3d acc_world_1 = orientation_ * (to.acc - state_.ba) - gravity_world_;
  const Eigen::Vector3d acc_world = 0.5 * (acc_world_0 + acc_world_1);
  state_.p += state_.v * dt + 0.5 * acc_world * dt * dt;
  state_.v += acc_world * dt;
  state_.timestamp = to.t;
  angular_velocity_ = to.gyr - state_.bg;
  last_integrated_ = to;
  return true;
}

void ImuPropagator::propagateCovariance(const Eigen::Vector3d& acc_body,
                                        const Eigen::Vector3d& rate, double dt) {
  // x_{k+1} = F x_k + noise for [dp, dtheta, dv, dba, dbg], at the state before the step:
  //   dp += dv dt;  dtheta = (I - [w]x dt) dtheta - dbg dt;  dv += -R [a]x dtheta dt - R dba dt.
  // The noise: what ImuNoise's mid-point model adds per step (as the preintegration).
  Covariance F = Covariance::Identity();
  F.block<3, 3>(kOffsetP, kOffsetV) = Eigen::Matrix3d::Identity() * dt;
  F.block<3, 3>(kOffsetR, kOffsetR) -= skewSymmetric(rate) * dt;
  F.block<3, 3>(kOffsetR, kOffsetBg) = -Eigen::Matrix3d::Identity() * dt;
  F.block<3, 3>(kOffsetV, kOffsetR) = -state_.R * skewSymmetric(acc_body) * dt;
  F.block<3, 3>(kOffsetV, kOffsetBa) = -state_.R * dt;
  const double dt2 = dt * dt;
  Covariance Q = Covariance::Zero();
  Q.block<3, 3>(kOffsetR, kOffsetR).diagonal().setConstant(noise_->attitudeStepVariance(dt));
  Q.block<3, 3>(kOffsetV, kOffsetV).diagonal().setConstant(noise_->velocityStepVariance(dt));
  Q.block<3, 3>(kOffsetBa, kOffsetBa).diagonal().setConstant(noise_->acc_w * noise_->acc_w * dt2);
  Q.block<3, 3>(kOffsetBg, kOffsetBg).diagonal().setConstant(noise_->gyr_w * noise_->gyr_w * dt2);
  *covariance_ = F * *covariance_ * F.transpose() + Q;
}

void ImuPropagator::trimSamples() {
  if (samples_.empty()) return;
  // A later rebase never goes back before the current base, and needs the sample at or before
  // its own time for interpolation: keep from the last sample at/before the base time. The
  // history bound caps the buffer when no state arrives (before initialization, or when lost).
  const double newest = samples_.back().t;
  while (samples_.size() > 1 &&
         ((has_base_ && samples_[1].t <= base_time_) || samples_.front().t < newest - history_)) {
    samples_.pop_front();
  }
}

}  // namespace vins_estimator
