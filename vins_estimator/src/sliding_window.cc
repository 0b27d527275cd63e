#include "vins_estimator/sliding_window.h"

#include <stdexcept>
#include <utility>

#include "vins_estimator/initial/gravity_aligned_world.h"
#include "vins_estimator/so3.h"

namespace vins_estimator {

void propagateState(BodyState& state, const ImuSample& from, const ImuSample& to,
                    const Eigen::Vector3d& gravity) {
  const double dt = to.t - from.t;
  if (dt <= 0.0) return;
  const Eigen::Vector3d a0 = state.R * (from.acc - state.ba) - gravity;
  const Eigen::Vector3d w_mid = 0.5 * (from.gyr + to.gyr) - state.bg;
  const Eigen::Quaterniond q_next =
      (Eigen::Quaterniond(state.R) * expQuaternion(w_mid * dt)).normalized();
  const Eigen::Vector3d a1 = q_next * (to.acc - state.ba) - gravity;
  const Eigen::Vector3d a_mid = 0.5 * (a0 + a1);
  state.p += state.v * dt + 0.5 * a_mid * dt * dt;
  state.v += a_mid * dt;
  state.R = q_next.toRotationMatrix();
  state.timestamp = to.t;
}

SlidingWindow::SlidingWindow(const ImuNoise& noise, double g_norm)
    : noise_(noise), gravity_(0.0, 0.0, g_norm) {
  noise_.validate();
}

void SlidingWindow::clear() {
  newest_ = -1;
  for (auto& f : frames_) f = BodyState();
  for (auto& p : preintegrations_) p.reset();
  at_rest_.fill(false);
}

bool SlidingWindow::anyAtRest() const {
  for (int i = 0; i <= newest_; ++i) {
    if (at_rest_[i]) return true;
  }
  return false;
}

void SlidingWindow::startFirstFrame(double timestamp) {
  clear();
  newest_ = 0;
  frames_[0].timestamp = timestamp;
}

void SlidingWindow::addFrame(double timestamp, const std::vector<ImuSample>& imu) {
  if (newest_ < 0) throw std::logic_error("SlidingWindow::addFrame before startFirstFrame");
  if (imu.size() < 2) throw std::invalid_argument("SlidingWindow::addFrame: no IMU interval");
  if (full()) throw std::logic_error("SlidingWindow::addFrame on a full window: slide first");
  const int slot = newest_ + 1;
  BodyState state = frames_[newest_];
  auto preintegration = std::make_unique<ImuPreintegration>(imu.front().acc, imu.front().gyr,
                                                            state.ba, state.bg, noise_, gravity_);
  for (size_t k = 1; k < imu.size(); ++k) {
    preintegration->push(imu[k].t - imu[k - 1].t, imu[k].acc, imu[k].gyr,
                         imu[k].bridged_gap);
    propagateState(state, imu[k - 1], imu[k], gravity_);
  }
  state.timestamp = timestamp;
  frames_[slot] = state;
  preintegrations_[slot] = std::move(preintegration);
  at_rest_[slot] = false;
  newest_ = slot;
}

void SlidingWindow::removeOldest() {
  if (!full()) throw std::logic_error("SlidingWindow::removeOldest on a window that is not full");
  for (int i = 0; i < kWindowSize; ++i) {
    frames_[i] = frames_[i + 1];
    preintegrations_[i] = std::move(preintegrations_[i + 1]);
    at_rest_[i] = at_rest_[i + 1];
  }
  at_rest_[kWindowSize] = false;
  // Frame 0 now has no predecessor in the window: its preintegration is never used.
  preintegrations_[0].reset();
  newest_ = kWindowSize - 1;
}

void SlidingWindow::removeSecondNewest() {
  if (!full()) {
    throw std::logic_error("SlidingWindow::removeSecondNewest on a window that is not full");
  }
  const int dropped = kWindowSize - 1;
  ImuPreintegration* merged = preintegrations_[dropped].get();
  const ImuPreintegration* newest = preintegrations_[kWindowSize].get();
  if (merged && newest) {
    for (const ImuPreintegration::Sample& s : newest->samples()) {
      merged->push(s.dt, s.acc, s.gyr, s.bridged_gap);
    }
  }
  frames_[dropped] = frames_[kWindowSize];
  at_rest_[dropped] = at_rest_[kWindowSize];
  at_rest_[kWindowSize] = false;
  preintegrations_[kWindowSize].reset();
  newest_ = kWindowSize - 1;
}

void SlidingWindow::writeParameterBlocks() {
  for (int i = 0; i <= newest_; ++i) {
    const BodyState& f = frames_[i];
    const Eigen::Quaterniond q(f.R);
    double* pose = pose_blocks_[i].data();
    pose[0] = f.p.x(); pose[1] = f.p.y(); pose[2] = f.p.z();
    pose[3] = q.x(); pose[4] = q.y(); pose[5] = q.z(); pose[6] = q.w();
    double* sb = speed_bias_blocks_[i].data();
    for (int k = 0; k < 3; ++k) {
      sb[k] = f.v[k];
      sb[3 + k] = f.ba[k];
      sb[6 + k] = f.bg[k];
    }
  }
}

void SlidingWindow::readParameterBlocks(bool keep_first_frame_gauge) {
  Eigen::Matrix3d gauge_rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d origin_before = frames_[0].p;
  Eigen::Vector3d origin_after = origin_before;
  if (keep_first_frame_gauge && newest_ >= 0) {
    const double* pose0 = pose_blocks_[0].data();
    const Eigen::Matrix3d R0_after =
        Eigen::Quaterniond(pose0[6], pose0[3], pose0[4], pose0[5]).normalized().toRotationMatrix();
    origin_after = Eigen::Vector3d(pose0[0], pose0[1], pose0[2]);
    const double yaw_change = yawOf(frames_[0].R) - yawOf(R0_after);
    gauge_rotation = Eigen::AngleAxisd(yaw_change, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  }
  for (int i = 0; i <= newest_; ++i) {
    const double* pose = pose_blocks_[i].data();
    const double* sb = speed_bias_blocks_[i].data();
    BodyState& f = frames_[i];
    const Eigen::Matrix3d R =
        Eigen::Quaterniond(pose[6], pose[3], pose[4], pose[5]).normalized().toRotationMatrix();
    f.R = gauge_rotation * R;
    f.p = gauge_rotation * (Eigen::Vector3d(pose[0], pose[1], pose[2]) - origin_after) +
          origin_before;
    f.v = gauge_rotation * Eigen::Vector3d(sb[0], sb[1], sb[2]);
    f.ba = Eigen::Vector3d(sb[3], sb[4], sb[5]);
    f.bg = Eigen::Vector3d(sb[6], sb[7], sb[8]);
  }
}

std::vector<CameraPose> SlidingWindow::cameraPoses(const Eigen::Matrix3d& R_bc,
                                                   const Eigen::Vector3d& t_bc) const {
  std::vector<CameraPose> poses;
  poses.reserve(newest_ + 1);
  for (int i = 0; i <= newest_; ++i) {
    poses.push_back(CameraPose::fromBody(frames_[i].R, frames_[i].p, R_bc, t_bc));
  }
  return poses;
}

}  // namespace vins_estimator
