// What the estimator reports after each frame, free of ROS types: the node turns these into
// messages, the offline runner into files.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "vins_estimator/body_state.h"
#include "vins_estimator/solve_outcome.h"

namespace vins_estimator {

// A 3-D point of a keyframe, with its observation in that keyframe (for the pose graph).
struct KeyframePoint {
  int feature_id = -1;
  Eigen::Vector3d world = Eigen::Vector3d::Zero();
  Eigen::Vector2d normalized = Eigen::Vector2d::Zero();  // (x, y) on the normalized plane
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();       // (u, v)
};

// The keyframe that the last marginalization made final (the original publishes the frame at
// window index kWindowSize - 2 when the oldest frame is marginalized).
struct KeyframeOutput {
  BodyState state;
  std::vector<KeyframePoint> points;
};

// What the visual-inertial alignment made of an initialization attempt, accepted or refused:
// lets a scorer check the refusals against ground truth (score_initialization.py).
struct AlignmentCandidate {
  double scale = 0.0;
  double scale_relative_std = 0.0;
  double residual_rms = 0.0;     // whitened
  int frames_before_window = 0;  // > 0: aligned over earlier attempts' frames too (SfmTrail)
  std::vector<double> stamps;  // the window's frames (IMU clock)
  // Their body positions, metric by `scale`, in the SfM reference camera's frame.
  std::vector<Eigen::Vector3d> positions;
};

enum class FrameOutcome {
  kInitializing,    // collecting frames / initialization not yet successful
  kInitialized,     // initialization succeeded with this frame
  kTracking,        // sliding-window optimization ran
  kFailureReset,    // failure detected: the estimator was reset (see message)
};

const char* toString(FrameOutcome outcome);

struct FrameReport {
  FrameOutcome outcome = FrameOutcome::kInitializing;
  std::string message;           // why initialization was refused / what failed
  bool keyframe = false;         // the 2nd newest frame was kept (oldest frame marginalized)
  double solve_ms = 0.0;         // window solve time of this frame (either window_solver)
  // That solve (iterations 0: none). Its failure is non-empty when it failed (linear solver
  // failure, unusable result): the window then keeps its last good state (an unusable result is
  // never read back; a linear solver failure keeps the steps taken before it).
  SolveOutcome solve;
  double total_ms = 0.0;         // everything the estimator did for this frame
  int features_in_window = 0;    // features with a depth estimate
};

}  // namespace vins_estimator
