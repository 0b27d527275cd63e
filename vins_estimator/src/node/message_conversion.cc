#include "vins_estimator/ros_io/message_conversion.h"

#include <cmath>
#include <limits>
#include <unordered_set>

namespace vins_estimator {
namespace ros_io {

const char* const kFeatureChannelNames[5] = {"id_of_point", "u_of_point", "v_of_point",
                                             "velocity_x_of_point", "velocity_y_of_point"};

namespace {
// The tracker writes z = 1 exactly; float rounding is all a valid message can differ by.
constexpr double kPlaneTolerance = 1e-4;
// Ids travel as float32: integers beyond 2^24 are no longer exact.
constexpr double kMaxExactId = 16777216.0;
}  // namespace

ImuSample imuSampleFromMsg(const sensor_msgs::Imu& msg) {
  ImuSample s;
  s.t = msg.header.stamp.toSec();
  s.acc = Eigen::Vector3d(msg.linear_acceleration.x, msg.linear_acceleration.y,
                          msg.linear_acceleration.z);
  s.gyr = Eigen::Vector3d(msg.angular_velocity.x, msg.angular_velocity.y, msg.angular_velocity.z);
  return s;
}

bool featureFrameFromCloud(const sensor_msgs::PointCloud& msg, FeatureFrame* frame,
                           std::string* error) {
  const size_t n = msg.points.size();
  if (msg.channels.size() != 5) {
    *error = "expected 5 channels (id_of_point, u_of_point, v_of_point, velocity_x_of_point, "
             "velocity_y_of_point), got " + std::to_string(msg.channels.size());
    return false;
  }
  for (size_t c = 0; c < 5; ++c) {
    if (msg.channels[c].name != kFeatureChannelNames[c]) {
      *error = "channel " + std::to_string(c) + " is '" + msg.channels[c].name + "', expected '" +
               kFeatureChannelNames[c] + "'";
      return false;
    }
    if (msg.channels[c].values.size() != n) {
      *error = "channel '" + msg.channels[c].name + "' has " +
               std::to_string(msg.channels[c].values.size()) + " values for " +
               std::to_string(n) + " points";
      return false;
    }
  }
  frame->timestamp = msg.header.stamp.toSec();
  frame->points.clear();
  frame->points.reserve(n);
  std::unordered_set<int> ids;
  for (size_t i = 0; i < n; ++i) {
    const geometry_msgs::Point32& p = msg.points[i];
    const float id_value = msg.channels[0].values[i];
    FeaturePoint f;
    f.normalized = Eigen::Vector3d(p.x, p.y, p.z);
    f.pixel = Eigen::Vector2d(msg.channels[1].values[i], msg.channels[2].values[i]);
    f.velocity = Eigen::Vector2d(msg.channels[3].values[i], msg.channels[4].values[i]);
    if (!f.normalized.allFinite() || !f.pixel.allFinite() || !f.velocity.allFinite() ||
        !std::isfinite(id_value)) {
      *error = "point " + std::to_string(i) + " has a non-finite value";
      return false;
    }
    if (std::abs(p.z - 1.0) > kPlaneTolerance) {
      *error = "point " + std::to_string(i) + " has z = " + std::to_string(p.z) +
               ", expected 1 (undistorted normalized coordinates)";
      return false;
    }
    if (id_value < 0.0f || id_value >= kMaxExactId || std::floor(id_value) != id_value) {
      *error = "point " + std::to_string(i) + " has id " + std::to_string(id_value) +
               ", expected a non-negative integer";
      return false;
    }
    f.id = static_cast<int>(id_value);
    if (!ids.insert(f.id).second) {
      *error = "feature id " + std::to_string(f.id) + " appears twice";
      return false;
    }
    f.normalized.z() = 1.0;
    frame->points.push_back(f);
  }
  return true;
}

sensor_msgs::PointCloud cloudFromFeatureFrame(const FeatureFrame& frame, const ros::Time& stamp,
                                              const std::string& frame_id) {
  sensor_msgs::PointCloud msg;
  msg.header.stamp = stamp;
  msg.header.frame_id = frame_id;
  msg.channels.resize(5);
  for (size_t c = 0; c < 5; ++c) {
    msg.channels[c].name = kFeatureChannelNames[c];
    msg.channels[c].values.reserve(frame.points.size());
  }
  msg.points.reserve(frame.points.size());
  for (const FeaturePoint& f : frame.points) {
    geometry_msgs::Point32 p;
    p.x = static_cast<float>(f.normalized.x() / f.normalized.z());
    p.y = static_cast<float>(f.normalized.y() / f.normalized.z());
    p.z = 1.0f;
    msg.points.push_back(p);
    msg.channels[0].values.push_back(static_cast<float>(f.id));
    msg.channels[1].values.push_back(static_cast<float>(f.pixel.x()));
    msg.channels[2].values.push_back(static_cast<float>(f.pixel.y()));
    msg.channels[3].values.push_back(static_cast<float>(f.velocity.x()));
    msg.channels[4].values.push_back(static_cast<float>(f.velocity.y()));
  }
  return msg;
}

int64_t toNanoseconds(const ros::Time& stamp) {
  return static_cast<int64_t>(stamp.sec) * 1000000000LL + static_cast<int64_t>(stamp.nsec);
}

ros::Time fromNanoseconds(int64_t stamp_ns) {
  if (stamp_ns < 0) return ros::Time();
  ros::Time t;
  t.sec = static_cast<uint32_t>(stamp_ns / 1000000000LL);
  t.nsec = static_cast<uint32_t>(stamp_ns % 1000000000LL);
  return t;
}

ros::Time fromSeconds(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0.0 ||
      seconds >= static_cast<double>(std::numeric_limits<uint32_t>::max())) {
    return ros::Time();
  }
  return ros::Time(seconds);
}

geometry_msgs::Pose poseMsg(const Eigen::Vector3d& p, const Eigen::Quaterniond& q_in) {
  const Eigen::Quaterniond q = q_in.normalized();
  geometry_msgs::Pose pose;
  pose.position.x = p.x();
  pose.position.y = p.y();
  pose.position.z = p.z();
  pose.orientation.w = q.w();
  pose.orientation.x = q.x();
  pose.orientation.y = q.y();
  pose.orientation.z = q.z();
  return pose;
}

geometry_msgs::TransformStamped transformMsg(const Eigen::Vector3d& p, const Eigen::Quaterniond& q,
                                             const ros::Time& stamp, const std::string& parent,
                                             const std::string& child) {
  geometry_msgs::TransformStamped tf;
  tf.header.stamp = stamp;
  tf.header.frame_id = parent;
  tf.child_frame_id = child;
  const geometry_msgs::Pose pose = poseMsg(p, q);
  tf.transform.translation.x = pose.position.x;
  tf.transform.translation.y = pose.position.y;
  tf.transform.translation.z = pose.position.z;
  tf.transform.rotation = pose.orientation;
  return tf;
}

nav_msgs::Odometry odometryMsg(const BodyState& state, const ros::Time& stamp,
                               const std::string& frame_id, const std::string& child_frame_id,
                               const Eigen::Vector3d& angular_velocity,
                               bool linear_velocity_in_body) {
  nav_msgs::Odometry odometry;
  odometry.header.stamp = stamp;
  odometry.header.frame_id = frame_id;
  odometry.child_frame_id = child_frame_id;
  odometry.pose.pose = poseMsg(state.p, state.orientation());
  const Eigen::Vector3d v = linear_velocity_in_body ? state.R.transpose() * state.v : state.v;
  odometry.twist.twist.linear.x = v.x();
  odometry.twist.twist.linear.y = v.y();
  odometry.twist.twist.linear.z = v.z();
  odometry.twist.twist.angular.x = angular_velocity.x();
  odometry.twist.twist.angular.y = angular_velocity.y();
  odometry.twist.twist.angular.z = angular_velocity.z();
  return odometry;
}

void setCovariance(const OdometryCovariance& covariance, nav_msgs::Odometry* msg) {
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) {
      msg->pose.covariance[6 * r + c] = covariance.pose(r, c);
      msg->twist.covariance[6 * r + c] = covariance.twist(r, c);
    }
  }
}

sensor_msgs::PointCloud worldPointCloud(const std::vector<Eigen::Vector3d>& points,
                                        const ros::Time& stamp, const std::string& frame_id) {
  sensor_msgs::PointCloud msg;
  msg.header.stamp = stamp;
  msg.header.frame_id = frame_id;
  msg.points.reserve(points.size());
  for (const Eigen::Vector3d& w : points) {
    geometry_msgs::Point32 p;
    p.x = static_cast<float>(w.x());
    p.y = static_cast<float>(w.y());
    p.z = static_cast<float>(w.z());
    msg.points.push_back(p);
  }
  return msg;
}

sensor_msgs::PointCloud keyframePointCloud(const KeyframeOutput& keyframe, const ros::Time& stamp,
                                           const std::string& frame_id) {
  sensor_msgs::PointCloud msg;
  msg.header.stamp = stamp;
  msg.header.frame_id = frame_id;
  msg.points.reserve(keyframe.points.size());
  msg.channels.reserve(keyframe.points.size());
  for (const KeyframePoint& kp : keyframe.points) {
    geometry_msgs::Point32 p;
    p.x = static_cast<float>(kp.world.x());
    p.y = static_cast<float>(kp.world.y());
    p.z = static_cast<float>(kp.world.z());
    msg.points.push_back(p);
    sensor_msgs::ChannelFloat32 observation;
    observation.values = {static_cast<float>(kp.normalized.x()),
                          static_cast<float>(kp.normalized.y()), static_cast<float>(kp.pixel.x()),
                          static_cast<float>(kp.pixel.y()), static_cast<float>(kp.feature_id)};
    msg.channels.push_back(std::move(observation));
  }
  return msg;
}

bool relocalizationRequestFromMsg(const sensor_msgs::PointCloud& msg,
                                  RelocalizationRequest* request, std::string* error) {
  if (msg.channels.empty() || msg.channels[0].values.size() < 8) {
    *error = "channel 0 must hold the old keyframe's pose and the keyframe index (8 values)";
    return false;
  }
  const std::vector<float>& v = msg.channels[0].values;
  for (size_t i = 0; i < 8; ++i) {
    if (!std::isfinite(v[i])) {
      *error = "non-finite pose or index";
      return false;
    }
  }
  const Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
  if (q.norm() < 0.5 || v[7] < 0.0f) {
    *error = "bad old keyframe orientation or negative keyframe index";
    return false;
  }
  request->timestamp = msg.header.stamp.toSec();
  request->keyframe_index = static_cast<int>(std::lround(v[7]));
  request->old_p = Eigen::Vector3d(v[0], v[1], v[2]);
  request->old_q = q.normalized();
  request->matches.clear();
  for (const geometry_msgs::Point32& p : msg.points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || p.z < 0.0f) {
      *error = "non-finite match or negative feature id";
      return false;
    }
    RelocalizationMatch m;
    m.feature_id = static_cast<int>(std::lround(p.z));
    m.old_normalized = Eigen::Vector2d(p.x, p.y);
    request->matches.push_back(m);
  }
  return true;
}

nav_msgs::Odometry reloRelativePoseMsg(const RelocalizationResult& result, const ros::Time& stamp) {
  nav_msgs::Odometry msg;
  msg.header.stamp = stamp;
  msg.header.frame_id = "world";
  msg.pose.pose = poseMsg(result.relative_t, result.relative_q);
  msg.twist.twist.linear.x = result.relative_yaw;
  msg.twist.twist.linear.y = result.keyframe_index;
  return msg;
}

}  // namespace ros_io
}  // namespace vins_estimator
