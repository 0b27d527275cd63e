// Publishes what the estimator knows after a frame on the original's topics (under the node's
// private namespace, i.e. /vins_estimator/...), plus tf world -> body -> camera (frame names from
// the config, OutputFrames). State topics are only published once the estimator is initialized;
// before that imu_propagate carries the IMU-only attitude, its position and yaw marked unknown.
#pragma once

#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <tf2_ros/transform_broadcaster.h>

#include "vins_estimator/estimation_loop.h"
#include "vins_estimator/odometry_covariance.h"

namespace vins_estimator {
namespace ros_io {

class EstimatorPublisher {
 public:
  EstimatorPublisher(ros::NodeHandle& private_nh, const EstimatorParams& params);

  // odometry, path, camera_pose, camera_pose_visual, point_cloud, history_cloud, key_poses,
  // keyframe_pose / keyframe_point (when the frame made a keyframe), extrinsic, tf;
  // relo_relative_pose when the frame's solve used a relocalization match, and from the first
  // one on relocalization_path (the odometry moved by the latest drift correction).
  // Everything but odometry and its tf, which publishOdometry sent as soon as the solve ended.
  void publishFrame(const ProcessedFrame& frame, const EstimationLoop& loop);
  // odometry and tf world -> body -> camera of a solved frame, with its covariance (unknown,
  // 1e6, when the solve gave none).
  void publishOdometry(int64_t stamp_ns, const BodyState& body,
                       const std::optional<StateCovariance>& covariance, const Eigen::Matrix3d& R_bc,
                       const Eigen::Vector3d& t_bc);
  // imu_propagate: the IMU-rate state, with the covariance of the state it was propagated from.
  void publishPropagated(const BodyState& state, const Eigen::Vector3d& angular_velocity,
                         const std::optional<StateCovariance>& covariance);
  // imu_propagate before the first initialization: attitude only (ImuAttitudeFilter).
  void publishAttitudeOnly(double stamp, const Eigen::Quaterniond& orientation,
                           const Eigen::Vector3d& angular_velocity, double tilt_sigma);

 private:
  void publishCamera(const BodyState& body, const Eigen::Matrix3d& R_bc,
                     const Eigen::Vector3d& t_bc, const ros::Time& stamp);
  void publishKeyPoses(const std::vector<BodyState>& window, const ros::Time& stamp);
  void publishKeyframe(const KeyframeOutput& keyframe, const EstimationLoop& loop);
  void publishTransforms(const BodyState& body, const Eigen::Matrix3d& R_bc,
                         const Eigen::Vector3d& t_bc, const ros::Time& stamp);
  TwistConvention twistConvention(bool has_angular_rate) const;
  // An Odometry of `state` in the output frames (OutputFrames) with `covariance`.
  nav_msgs::Odometry stateOdometry(const BodyState& state, const ros::Time& stamp,
                                   const Eigen::Vector3d& angular_velocity,
                                   const OdometryCovariance& covariance) const;
  OdometryCovariance publishedCovariance(const BodyState& state,
                                         const std::optional<StateCovariance>& covariance,
                                         bool has_angular_rate) const;

  EstimatorParams params_;
  ros::Publisher odometry_pub_, path_pub_, point_cloud_pub_, history_cloud_pub_;
  ros::Publisher camera_pose_pub_, camera_pose_visual_pub_, keyframe_pose_pub_,
      keyframe_point_pub_;
  ros::Publisher extrinsic_pub_, imu_propagate_pub_, key_poses_pub_;
  ros::Publisher relocalization_path_pub_, relo_relative_pose_pub_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;
  nav_msgs::Path path_, relocalization_path_;
  std::optional<RelocalizationResult> last_relocalization_;
};

}  // namespace ros_io
}  // namespace vins_estimator
