// ROS messages in and out of the pose graph node; plain functions, testable without roscore.
// keyframe_point (vins_estimator's layout): points[i] = world position of feature i, channels[i]
// = [x, y, u, v, feature_id] (normalized-plane and pixel observation in the keyframe, its id).
#pragma once

#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <ros/time.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud.h>
#include <visualization_msgs/Marker.h>
#include <visualization_msgs/MarkerArray.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "pose_graph/keyframe_data.h"
#include "pose_graph/pose_graph.h"
#include "vins_estimator/ros_io/message_conversion.h"

namespace pose_graph {
namespace ros_io {

// Stamps and poses convert as the estimator's messages do (one implementation for both nodes).
using vins_estimator::ros_io::fromNanoseconds;
using vins_estimator::ros_io::poseMsg;
using vins_estimator::ros_io::toNanoseconds;

// Pose of an Odometry message; false (reason in `error`) when non-finite or q is not unit.
bool poseFromOdometry(const nav_msgs::Odometry& msg, Eigen::Vector3d* p, Eigen::Quaterniond* q,
                      std::string* error);

// A keyframe from its pose, points and image (mono8 / 8UC1 only). False with the reason on any
// malformed part; `input` is then unspecified.
bool keyframeInputFromMsgs(const nav_msgs::Odometry& pose, const sensor_msgs::PointCloud& points,
                           const sensor_msgs::Image& image, KeyframeInput* input,
                           std::string* error);

// relo_relative_pose: pose = the refined loop's relative pose, twist.linear.x = relative yaw
// (rad), twist.linear.y = the current keyframe's index.
struct LoopUpdate {
  int index = -1;
  Eigen::Vector3d relative_t = Eigen::Vector3d::Zero();
  Eigen::Quaterniond relative_q = Eigen::Quaterniond::Identity();
  double relative_yaw = 0.0;
};
bool loopUpdateFromMsg(const nav_msgs::Odometry& msg, LoopUpdate* update, std::string* error);

// The corrected odometry in `frame_id`: pose replaced, its covariance turned by the correction's
// rotation, and the linear velocity too when it is in the world frame (a twist in the child
// frame stays as it is).
nav_msgs::Odometry correctedOdometry(const nav_msgs::Odometry& vio, const Eigen::Vector3d& p,
                                     const Eigen::Quaterniond& q, const Eigen::Quaterniond& q_vio,
                                     const std::string& frame_id, bool twist_in_child_frame);

geometry_msgs::PoseStamped poseStamped(const Eigen::Vector3d& p, const Eigen::Quaterniond& q,
                                       int64_t stamp_ns, const Eigen::Vector3d& shift,
                                       const std::string& frame_id);

// match_points (the original's relocalization message): header.stamp = the current keyframe's,
// points[i] = (old keyframe normalized x, y, current feature id); channels[0] = the old
// keyframe's corrected pose and the current keyframe's index [tx, ty, tz, qw, qx, qy, qz,
// current_index] (the estimator echoes the index in relo_relative_pose).
sensor_msgs::PointCloud matchPointsMsg(const LoopConstraint& loop, const GraphKeyframe& current,
                                       const GraphKeyframe& old, const std::string& frame_id);

// LINE_LIST of the loop edges between corrected keyframe positions (pose_graph topic).
visualization_msgs::MarkerArray loopEdgeMarkers(const std::vector<GraphKeyframe>& keyframes,
                                                const Eigen::Vector3d& shift,
                                                const std::string& frame_id);

}  // namespace ros_io
}  // namespace pose_graph
