// Relocalization (paper VII): the pose graph found a loop for one of the estimator's keyframes
// and sends back the matched observations in the old keyframe (/pose_graph/match_points). The
// next window solve adds them as visual measurements of the old keyframe, whose pose is a free
// parameter, so the loop's relative pose is re-estimated with the window's depths and poses
// (more accurate than the single PnP of the pose graph); the result goes back to the pose graph
// (/vins_estimator/relo_relative_pose), which updates the loop edge.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <vector>

namespace vins_estimator {

// One feature of the current keyframe matched in the old keyframe.
struct RelocalizationMatch {
  int feature_id = -1;
  Eigen::Vector2d old_normalized = Eigen::Vector2d::Zero();  // (x, y) in the old camera
};

struct RelocalizationRequest {
  double timestamp = 0.0;  // s: the current keyframe's image stamp (its keyframe_pose header)
  int keyframe_index = -1;  // the pose graph's index of that keyframe (echoed in the result)
  // The old keyframe's body pose as the pose graph has it (loop-corrected world frame).
  Eigen::Vector3d old_p = Eigen::Vector3d::Zero();
  Eigen::Quaterniond old_q = Eigen::Quaterniond::Identity();
  std::vector<RelocalizationMatch> matches;
};

struct RelocalizationResult {
  double timestamp = 0.0;
  int keyframe_index = -1;
  // T_old_cur = T_w_old^-1 * T_w_cur (body frames): the refined loop edge.
  Eigen::Vector3d relative_t = Eigen::Vector3d::Zero();
  Eigen::Quaterniond relative_q = Eigen::Quaterniond::Identity();
  double relative_yaw = 0.0;  // rad, yaw(cur) - yaw(old), wrapped to (-pi, pi]
  int matches_used = 0;
  // The yaw + translation that maps the estimator's (drifting) world frame onto the pose graph's:
  // p_graph = drift_q * p_vio + drift_t (the original's relocalization_path).
  Eigen::Quaterniond drift_q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d drift_t = Eigen::Vector3d::Zero();
};

// angle wrapped to (-pi, pi]. (Yaw of a rotation: yawOf in initial/gravity_aligned_world.h.)
double wrapAngle(double angle);

// The result for a keyframe at (p_cur, q_cur) in the estimator's frame whose old keyframe the
// window solve placed at (p_old_vio, q_old_vio); request gives the old pose in the graph's frame.
RelocalizationResult relocalizationResult(const RelocalizationRequest& request,
                                          const Eigen::Vector3d& p_cur,
                                          const Eigen::Quaterniond& q_cur,
                                          const Eigen::Vector3d& p_old_vio,
                                          const Eigen::Quaterniond& q_old_vio, int matches_used);

}  // namespace vins_estimator
