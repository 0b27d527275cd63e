// The data that crosses the boundary between the pose graph's two halves: place recognition
// (src/place_recognition/: BRIEF, bag of words, loop verification) and the 4-DOF graph
// (src/graph/). ROS-free; the node fills KeyframeInput from /vins_estimator/keyframe_pose,
// keyframe_point and the image of the same stamp.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <vector>

namespace pose_graph {

// A 3-D point of a keyframe with its observation in that keyframe (from keyframe_point).
struct KeyframePointObservation {
  int feature_id = -1;
  Eigen::Vector3d world = Eigen::Vector3d::Zero();       // in the VIO world frame
  Eigen::Vector2d normalized = Eigen::Vector2d::Zero();  // (x, y) on the camera's normalized plane
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();       // (u, v), distorted image
};

// One keyframe of the estimator, as it arrives.
struct KeyframeInput {
  double timestamp = 0.0;  // s
  // Body (IMU) pose in the VIO world frame (drifting; the graph corrects it).
  Eigen::Vector3d p_vio = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_vio = Eigen::Quaterniond::Identity();
  std::vector<KeyframePointObservation> points;
  cv::Mat image;  // CV_8UC1 grey image of the same stamp (may be released after description)
};

// A verified loop: the current keyframe `current_index` sees the place of the older keyframe
// `old_index`. The relative pose is the current body pose expressed in the old body frame,
//   T_old_cur = T_w_old^-1 * T_w_cur,
// measured by PnP of the current keyframe's 3-D points in the old keyframe's image.
struct LoopConstraint {
  int current_index = -1;
  int old_index = -1;
  Eigen::Vector3d relative_t = Eigen::Vector3d::Zero();
  Eigen::Quaterniond relative_q = Eigen::Quaterniond::Identity();
  double relative_yaw = 0.0;  // rad, yaw(T_w_cur) - yaw(T_w_old), wrapped to (-pi, pi]
  int inliers = 0;            // PnP inliers that support it
  // Matched pairs, for /pose_graph/match_points (relocalization): the old keyframe's normalized
  // observation and the current keyframe's feature id of each inlier.
  std::vector<Eigen::Vector2d> old_normalized;
  std::vector<int> current_feature_ids;
};

}  // namespace pose_graph
