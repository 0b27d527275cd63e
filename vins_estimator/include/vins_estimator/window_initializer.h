// Visual-inertial initialization of a full window (paper V): vision-only SfM, visual-inertial
// alignment (gyro bias, velocities, gravity, scale) and the move into the gravity-aligned world.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "vins_estimator/estimator_outputs.h"
#include "vins_estimator/feature_manager.h"
#include "vins_estimator/initial/initial_sfm.h"
#include "vins_estimator/initial/sfm_trail.h"
#include "vins_estimator/initial/visual_inertial_alignment.h"
#include "vins_estimator/sliding_window.h"

namespace vins_estimator {

struct InitializationResult {
  bool success = false;
  std::string reason;  // why it was refused
  double scale = 0.0;
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();
  double sfm_rms_px = 0.0;
  double alignment_residual_rms = 0.0;  // whitened (AlignmentResult::residual_rms)
  double gravity_std_deg = 0.0;
  // Frames before the window the alignment used (SfmTrail), and their span (s); 0 when the
  // window alone observed the scale.
  int frames_before_window = 0;
  double span_before_window = 0.0;
  // With frames before the window: the relative std of the scale from what they add to the
  // window's information (the alignment's information over the chain minus the window's own),
  // for WindowOptimizer::setDistancePrior; 0 when they add none.
  double scale_std_before_window = 0.0;
  // The alignment that decided (over the chain when it was tried), when it gave a positive
  // scale: also when it then refused.
  std::optional<AlignmentCandidate> alignment_candidate;
};

class WindowInitializer {
 public:
  WindowInitializer(const SfmOptions& sfm_options, const AlignmentOptions& alignment_options,
                    const SfmTrailOptions& trail_options = SfmTrailOptions());

  // On success the window's states (R, p, v, bg of every frame) are in the world frame, its
  // preintegrations repropagated with the estimated biases, and `features` holds metric
  // depths. On failure nothing observable changed except feature depths (cleared).
  // Each successful SfM is kept (SfmTrail): when the window alone leaves the scale poorly
  // observable, the alignment is tried again over the window and the frames earlier attempts
  // reconstructed before it.
  InitializationResult initialize(SlidingWindow& window, FeatureManager& features,
                                  const Eigen::Matrix3d& R_bc, const Eigen::Vector3d& t_bc);

  // Forgets the earlier attempts (after an initialization, or when the window restarts).
  void reset() { trail_.clear(); }

 private:
  InitialSfM sfm_;
  AlignmentOptions alignment_options_;
  SfmTrail trail_;
};

}  // namespace vins_estimator
