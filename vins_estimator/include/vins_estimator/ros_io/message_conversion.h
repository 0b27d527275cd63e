// Conversions between ROS messages and the estimator's ROS-free types. The feature message is
// the tracker's sensor_msgs/PointCloud contract (interfaces.md): points = undistorted (x, y, 1),
// channels in this order: id_of_point, u_of_point, v_of_point, velocity_x_of_point,
// velocity_y_of_point, one value per point each.
#pragma once

#include <geometry_msgs/Pose.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/time.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/PointCloud.h>

#include <cstdint>
#include <string>
#include <vector>

#include "vins_estimator/estimator_outputs.h"
#include "vins_estimator/measurements.h"
#include "vins_estimator/odometry_covariance.h"
#include "vins_estimator/relocalization.h"

namespace vins_estimator {
namespace ros_io {

// Channel names of the feature message, in their required order.
extern const char* const kFeatureChannelNames[5];

ImuSample imuSampleFromMsg(const sensor_msgs::Imu& msg);

// Parses a feature message. On a malformed message (wrong channel count, names or sizes,
// non-finite values, a point not on the z = 1 plane, a negative, fractional or repeated id)
// returns false and says why in `error`; `frame` is then unspecified.
bool featureFrameFromCloud(const sensor_msgs::PointCloud& msg, FeatureFrame* frame,
                           std::string* error);

// The feature message of `frame` (values rounded to the message's float precision).
sensor_msgs::PointCloud cloudFromFeatureFrame(const FeatureFrame& frame, const ros::Time& stamp,
                                              const std::string& frame_id = "world");

int64_t toNanoseconds(const ros::Time& stamp);
ros::Time fromNanoseconds(int64_t stamp_ns);
// A ros::Time from seconds, or the zero time for values ros::Time cannot hold.
ros::Time fromSeconds(double seconds);

geometry_msgs::Pose poseMsg(const Eigen::Vector3d& p, const Eigen::Quaterniond& q);

// The tf transform `parent` -> `child`: the pose (p, q) of child in parent.
geometry_msgs::TransformStamped transformMsg(const Eigen::Vector3d& p, const Eigen::Quaterniond& q,
                                             const ros::Time& stamp, const std::string& parent,
                                             const std::string& child);

// Odometry of `state` in `frame_id`; twist.linear = world velocity (body velocity with
// `linear_velocity_in_body`), twist.angular = body rate. Covariances zero (setCovariance).
nav_msgs::Odometry odometryMsg(const BodyState& state, const ros::Time& stamp,
                               const std::string& frame_id, const std::string& child_frame_id,
                               const Eigen::Vector3d& angular_velocity = Eigen::Vector3d::Zero(),
                               bool linear_velocity_in_body = false);

// Writes the pose and twist covariance (row-major 6 x 6, ROS order) into `msg`.
void setCovariance(const OdometryCovariance& covariance, nav_msgs::Odometry* msg);

// Plain cloud of world points (point_cloud, history_cloud).
sensor_msgs::PointCloud worldPointCloud(const std::vector<Eigen::Vector3d>& points,
                                        const ros::Time& stamp,
                                        const std::string& frame_id = "world");

// keyframe_point, the original's layout that the pose graph reads: points[i] = world position of
// feature i; channels[i] (one channel per point) holds values [x, y, u, v, feature_id]: its
// normalized-plane and pixel observation in the keyframe and its id.
sensor_msgs::PointCloud keyframePointCloud(const KeyframeOutput& keyframe, const ros::Time& stamp,
                                           const std::string& frame_id = "world");

// /pose_graph/match_points (the original's relocalization message): header.stamp = the current
// keyframe's image stamp, points[i] = (old keyframe normalized x, y, current feature id),
// channels[0] = [old tx, ty, tz, qw, qx, qy, qz, current keyframe index] (old pose in the pose
// graph's corrected world frame). Returns false and says why on a malformed message.
bool relocalizationRequestFromMsg(const sensor_msgs::PointCloud& msg,
                                  RelocalizationRequest* request, std::string* error);

// /vins_estimator/relo_relative_pose: pose = T_old_cur, twist.linear.x = relative yaw (rad),
// twist.linear.y = the current keyframe's index (what the pose graph reads back).
nav_msgs::Odometry reloRelativePoseMsg(const RelocalizationResult& result, const ros::Time& stamp);

}  // namespace ros_io
}  // namespace vins_estimator
