#include "node/estimator_publisher.h"

#include <nav_msgs/Odometry.h>
#include <sensor_msgs/PointCloud.h>
#include <visualization_msgs/Marker.h>
#include <visualization_msgs/MarkerArray.h>

#include "vins_estimator/ros_io/markers.h"
#include "vins_estimator/ros_io/message_conversion.h"

namespace vins_estimator {
namespace ros_io {

namespace {
constexpr uint32_t kQueue = 1000;
}  // namespace

EstimatorPublisher::EstimatorPublisher(ros::NodeHandle& private_nh, const EstimatorParams& params)
    : params_(params) {
  odometry_pub_ = private_nh.advertise<nav_msgs::Odometry>("odometry", kQueue);
  path_pub_ = private_nh.advertise<nav_msgs::Path>("path", kQueue);
  point_cloud_pub_ = private_nh.advertise<sensor_msgs::PointCloud>("point_cloud", kQueue);
  history_cloud_pub_ = private_nh.advertise<sensor_msgs::PointCloud>("history_cloud", kQueue);
  camera_pose_pub_ = private_nh.advertise<nav_msgs::Odometry>("camera_pose", kQueue);
  camera_pose_visual_pub_ =
      private_nh.advertise<visualization_msgs::MarkerArray>("camera_pose_visual", kQueue);
  keyframe_pose_pub_ = private_nh.advertise<nav_msgs::Odometry>("keyframe_pose", kQueue);
  keyframe_point_pub_ = private_nh.advertise<sensor_msgs::PointCloud>("keyframe_point", kQueue);
  extrinsic_pub_ = private_nh.advertise<nav_msgs::Odometry>("extrinsic", kQueue);
  imu_propagate_pub_ = private_nh.advertise<nav_msgs::Odometry>("imu_propagate", kQueue);
  key_poses_pub_ = private_nh.advertise<visualization_msgs::Marker>("key_poses", kQueue);
  relocalization_path_pub_ = private_nh.advertise<nav_msgs::Path>("relocalization_path", kQueue);
  relo_relative_pose_pub_ = private_nh.advertise<nav_msgs::Odometry>("relo_relative_pose", kQueue);
  path_.header.frame_id = params_.frames.world;
  relocalization_path_.header.frame_id = params_.frames.world;
}

TwistConvention EstimatorPublisher::twistConvention(bool has_angular_rate) const {
  TwistConvention twist;
  twist.linear_in_body_frame = params_.frames.twist_in_child_frame;
  twist.has_angular_rate = has_angular_rate;
  twist.gyro_noise_sigma = params_.gyr_n;
  return twist;
}

nav_msgs::Odometry EstimatorPublisher::stateOdometry(
    const BodyState& state, const ros::Time& stamp, const Eigen::Vector3d& angular_velocity,
    const OdometryCovariance& covariance) const {
  nav_msgs::Odometry msg = odometryMsg(state, stamp, params_.frames.world,
                                       params_.frames.odometry_child, angular_velocity,
                                       params_.frames.twist_in_child_frame);
  setCovariance(covariance, &msg);
  return msg;
}

OdometryCovariance EstimatorPublisher::publishedCovariance(
    const BodyState& state, const std::optional<StateCovariance>& covariance,
    bool has_angular_rate) const {
  // A zero covariance would read as certainty to a fuser: without one, everything is unknown.
  return covariance ? odometryCovariance(state, *covariance, twistConvention(has_angular_rate))
                    : unknownCovariance();
}

void EstimatorPublisher::publishOdometry(int64_t stamp_ns, const BodyState& body,
                                         const std::optional<StateCovariance>& covariance,
                                         const Eigen::Matrix3d& R_bc,
                                         const Eigen::Vector3d& t_bc) {
  const ros::Time stamp = fromNanoseconds(stamp_ns);
  odometry_pub_.publish(stateOdometry(body, stamp, Eigen::Vector3d::Zero(),
                                      publishedCovariance(body, covariance, false)));
  publishTransforms(body, R_bc, t_bc, stamp);
}

void EstimatorPublisher::publishFrame(const ProcessedFrame& frame, const EstimationLoop& loop) {
  const Estimator& estimator = loop.estimator();
  if (!estimator.hasPose()) return;
  const ros::Time stamp = fromNanoseconds(frame.stamp_ns);
  const BodyState body = estimator.latestState();
  const Eigen::Matrix3d R_bc = estimator.extrinsicRotation();
  const Eigen::Vector3d t_bc = estimator.extrinsicTranslation();

  geometry_msgs::PoseStamped pose;
  pose.header.stamp = stamp;
  pose.header.frame_id = params_.frames.world;
  pose.pose = poseMsg(body.p, body.orientation());
  path_.header.stamp = stamp;
  path_.poses.push_back(pose);
  path_pub_.publish(path_);

  if (const std::optional<RelocalizationResult> relocalization = estimator.relocalization()) {
    relo_relative_pose_pub_.publish(reloRelativePoseMsg(*relocalization, stamp));
    last_relocalization_ = relocalization;
  }
  if (last_relocalization_) {
    geometry_msgs::PoseStamped corrected = pose;
    corrected.pose = poseMsg(last_relocalization_->drift_q * body.p + last_relocalization_->drift_t,
                             last_relocalization_->drift_q * body.orientation());
    relocalization_path_.header.stamp = stamp;
    relocalization_path_.poses.push_back(corrected);
    relocalization_path_pub_.publish(relocalization_path_);
  }

  publishCamera(body, R_bc, t_bc, stamp);
  // Before initialization (the pose from a start at rest) the window has no states to show.
  if (!estimator.initialized()) return;
  publishKeyPoses(estimator.windowStates(), stamp);
  point_cloud_pub_.publish(worldPointCloud(estimator.windowPoints(), stamp, params_.frames.world));
  history_cloud_pub_.publish(
      worldPointCloud(estimator.marginalizedPoints(), stamp, params_.frames.world));
  if (const std::optional<KeyframeOutput> keyframe = estimator.newKeyframe()) {
    publishKeyframe(*keyframe, loop);
  }

  BodyState extrinsic;
  extrinsic.p = t_bc;
  extrinsic.R = R_bc;
  extrinsic_pub_.publish(
      odometryMsg(extrinsic, stamp, params_.frames.body, params_.frames.camera));
}

void EstimatorPublisher::publishPropagated(const BodyState& state,
                                           const Eigen::Vector3d& angular_velocity,
                                           const std::optional<StateCovariance>& covariance) {
  // The last solve's covariance, at the propagated state (the growth over the 0.1 s since that
  // solve is not added).
  imu_propagate_pub_.publish(stateOdometry(state, fromSeconds(state.timestamp), angular_velocity,
                                           publishedCovariance(state, covariance, true)));
}

void EstimatorPublisher::publishAttitudeOnly(double stamp, const Eigen::Quaterniond& orientation,
                                             const Eigen::Vector3d& angular_velocity,
                                             double tilt_sigma) {
  BodyState state;
  state.R = orientation.toRotationMatrix();
  imu_propagate_pub_.publish(stateOdometry(state, fromSeconds(stamp), angular_velocity,
                                           attitudeOnlyCovariance(tilt_sigma,
                                                                  twistConvention(true))));
}

void EstimatorPublisher::publishCamera(const BodyState& body, const Eigen::Matrix3d& R_bc,
                                       const Eigen::Vector3d& t_bc, const ros::Time& stamp) {
  BodyState camera;
  camera.p = body.p + body.R * t_bc;
  camera.R = body.R * R_bc;
  camera_pose_pub_.publish(odometryMsg(camera, stamp, params_.frames.world, params_.frames.camera));
  FrustumStyle style;
  style.size = params_.visualize_camera_size;
  style.aspect = static_cast<double>(params_.image_width) / params_.image_height;
  camera_pose_visual_pub_.publish(
      cameraFrustumMarkers(camera.p, camera.orientation(), style, stamp, params_.frames.world));
}

void EstimatorPublisher::publishKeyPoses(const std::vector<BodyState>& window,
                                         const ros::Time& stamp) {
  std::vector<Eigen::Vector3d> positions;
  for (const BodyState& s : window) positions.push_back(s.p);
  key_poses_pub_.publish(
      sphereListMarker(positions, "key_poses", 0.05, stamp, params_.frames.world));
}

void EstimatorPublisher::publishKeyframe(const KeyframeOutput& keyframe,
                                         const EstimationLoop& loop) {
  // The keyframe's state is on the IMU clock; its message carries the image stamp.
  const double image_time = keyframe.state.timestamp - loop.estimator().timeOffset();
  const ros::Time stamp = fromNanoseconds(loop.stampNsOf(image_time));
  keyframe_pose_pub_.publish(
      odometryMsg(keyframe.state, stamp, params_.frames.world, params_.frames.body));
  keyframe_point_pub_.publish(keyframePointCloud(keyframe, stamp, params_.frames.world));
}

void EstimatorPublisher::publishTransforms(const BodyState& body, const Eigen::Matrix3d& R_bc,
                                           const Eigen::Vector3d& t_bc, const ros::Time& stamp) {
  tf_broadcaster_.sendTransform(transformMsg(body.p, body.orientation(), stamp,
                                             params_.frames.world, params_.frames.body));
  tf_broadcaster_.sendTransform(transformMsg(t_bc, Eigen::Quaterniond(R_bc), stamp,
                                             params_.frames.body, params_.frames.camera));
}

}  // namespace ros_io
}  // namespace vins_estimator
