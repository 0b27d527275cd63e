// The states of the frames in the sliding window, their IMU preintegrations, and the flat
// parameter arrays that Ceres optimizes (the factors' block layout, state_layout.h).
#pragma once

#include <array>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vins_estimator/body_state.h"
#include "vins_estimator/feature_manager.h"
#include "vins_estimator/imu_preintegration.h"
#include "vins_estimator/measurements.h"
#include "vins_estimator/state_layout.h"
#include "vins_estimator/window_size.h"

namespace vins_estimator {

class SlidingWindow {
 public:
  SlidingWindow(const ImuNoise& noise, double g_norm);

  // Frames 0 .. newest() hold data; newest() grows to kWindowSize and stays there.
  int newest() const { return newest_; }
  bool full() const { return newest_ == kWindowSize; }

  BodyState& frame(int i) { return frames_[i]; }
  const BodyState& frame(int i) const { return frames_[i]; }
  // Preintegration from frame i - 1 to frame i (null for i = 0 / before the first IMU).
  ImuPreintegration* preintegration(int i) { return preintegrations_[i].get(); }
  const ImuPreintegration* preintegration(int i) const { return preintegrations_[i].get(); }

  // Starts the first frame of an empty window.
  void startFirstFrame(double timestamp);
  // Opens the slot after the newest frame, initialized from the newest frame's state, and
  // integrates `imu` (which starts at the previous frame's time and ends at this frame's) into
  // its preintegration while propagating its state. A full window must be slid first.
  void addFrame(double timestamp, const std::vector<ImuSample>& imu);

  // Drops frame 0 (the rest shift down); requires a full window.
  void removeOldest();
  // Drops frame kWindowSize - 1: the newest frame takes its slot, its IMU interval is appended
  // to the preintegration of the dropped one. Requires a full window.
  void removeSecondNewest();

  void clear();

  // Frame i was taken at rest (initial/standstill.h): its velocity is zero and, with its
  // neighbour at rest, its pose unchanged. Set by the estimator; moves with the frame.
  bool atRest(int i) const { return at_rest_[i]; }
  void setAtRest(int i, bool at_rest) { at_rest_[i] = at_rest; }
  bool anyAtRest() const;

  // Ceres parameter blocks of frame i (stable addresses for the lifetime of the window).
  double* poseBlock(int i) { return pose_blocks_[i].data(); }
  double* speedBiasBlock(int i) { return speed_bias_blocks_[i].data(); }
  // States -> parameter blocks, for frames 0 .. newest().
  void writeParameterBlocks();
  // Parameter blocks -> states. Optimization leaves the 4 unobservable DOF (yaw, position) free
  // up to the prior; `keep_first_frame_gauge` rotates/shifts the solution back so that frame 0
  // keeps its position and yaw, as the paper's gauge handling does.
  void readParameterBlocks(bool keep_first_frame_gauge);

  // Camera poses of frames 0 .. newest() for the given extrinsic.
  std::vector<CameraPose> cameraPoses(const Eigen::Matrix3d& R_bc,
                                      const Eigen::Vector3d& t_bc) const;

  const Eigen::Vector3d& gravity() const { return gravity_; }
  const ImuNoise& noise() const { return noise_; }
  // The noise of the preintegrations started from now on (those in the window keep theirs).
  // Throws std::invalid_argument on an invalid noise.
  void setNoise(const ImuNoise& noise) {
    noise.validate();
    noise_ = noise;
  }

 private:
  ImuNoise noise_;
  Eigen::Vector3d gravity_;
  int newest_ = -1;  // -1: empty
  std::array<BodyState, kWindowFrames> frames_;
  std::array<std::unique_ptr<ImuPreintegration>, kWindowFrames> preintegrations_;
  std::array<bool, kWindowFrames> at_rest_{};
  std::array<std::array<double, kPoseSize>, kWindowFrames> pose_blocks_{};
  std::array<std::array<double, kSpeedBiasSize>, kWindowFrames> speed_bias_blocks_{};
};

// One mid-point step of the state with the IMU (world frame, gravity g^w pointing up as in the
// paper: a_world = R (acc - ba) - g).
void propagateState(BodyState& state, const ImuSample& from, const ImuSample& to,
                    const Eigen::Vector3d& gravity);

}  // namespace vins_estimator
