#include "node/message_conversion.h"

#include <cv_bridge/cv_bridge.h>
#include <sensor_msgs/image_encodings.h>

#include <cmath>

namespace pose_graph {
namespace ros_io {

namespace {

bool finite(const geometry_msgs::Pose& pose) {
  const auto& p = pose.position;
  const auto& q = pose.orientation;
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && std::isfinite(q.w) &&
         std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z);
}

bool poseOf(const geometry_msgs::Pose& pose, Eigen::Vector3d* p, Eigen::Quaterniond* q,
            std::string* error) {
  if (!finite(pose)) {
    *error = "non-finite pose";
    return false;
  }
  *p = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  *q = Eigen::Quaterniond(pose.orientation.w, pose.orientation.x, pose.orientation.y,
                          pose.orientation.z);
  if (std::abs(q->norm() - 1.0) > 1e-3) {
    *error = "orientation quaternion of norm " + std::to_string(q->norm());
    return false;
  }
  q->normalize();
  return true;
}

geometry_msgs::Point pointMsg(const Eigen::Vector3d& p) {
  geometry_msgs::Point point;
  point.x = p.x();
  point.y = p.y();
  point.z = p.z();
  return point;
}

}  // namespace

bool poseFromOdometry(const nav_msgs::Odometry& msg, Eigen::Vector3d* p, Eigen::Quaterniond* q,
                      std::string* error) {
  return poseOf(msg.pose.pose, p, q, error);
}

bool keyframeInputFromMsgs(const nav_msgs::Odometry& pose, const sensor_msgs::PointCloud& points,
                           const sensor_msgs::Image& image, KeyframeInput* input,
                           std::string* error) {
  if (!poseOf(pose.pose.pose, &input->p_vio, &input->q_vio, error)) return false;
  input->timestamp = pose.header.stamp.toSec();
  if (points.channels.size() != points.points.size()) {
    *error = "keyframe_point has " + std::to_string(points.points.size()) + " points but " +
             std::to_string(points.channels.size()) + " channels (one per point expected)";
    return false;
  }
  input->points.clear();
  input->points.reserve(points.points.size());
  for (size_t i = 0; i < points.points.size(); ++i) {
    const std::vector<float>& v = points.channels[i].values;
    if (v.size() < 5) {
      *error = "keyframe_point channel " + std::to_string(i) + " has " +
               std::to_string(v.size()) + " values, expected [x, y, u, v, id]";
      return false;
    }
    const geometry_msgs::Point32& w = points.points[i];
    KeyframePointObservation obs;
    obs.world = Eigen::Vector3d(w.x, w.y, w.z);
    obs.normalized = Eigen::Vector2d(v[0], v[1]);
    obs.pixel = Eigen::Vector2d(v[2], v[3]);
    if (!obs.world.allFinite() || !obs.normalized.allFinite() || !obs.pixel.allFinite() ||
        !std::isfinite(v[4]) || v[4] < 0.0f) {
      *error = "keyframe_point " + std::to_string(i) + " has a non-finite value or bad id";
      return false;
    }
    obs.feature_id = static_cast<int>(std::lround(v[4]));
    input->points.push_back(obs);
  }
  if (image.encoding != sensor_msgs::image_encodings::MONO8 &&
      image.encoding != sensor_msgs::image_encodings::TYPE_8UC1) {
    *error = "image encoding '" + image.encoding + "' (mono8 expected)";
    return false;
  }
  if (image.width == 0 || image.height == 0 || image.step < image.width ||
      image.data.size() < static_cast<size_t>(image.step) * image.height) {
    *error = "image of " + std::to_string(image.width) + "x" + std::to_string(image.height) +
             " with " + std::to_string(image.data.size()) + " bytes";
    return false;
  }
  try {
    // A copy: the keyframe may keep its image after the message is gone. 8UC1 is grey already
    // (cv_bridge refuses to "convert" it to mono8), so it is copied as it is.
    input->image = image.encoding == sensor_msgs::image_encodings::TYPE_8UC1
                       ? cv_bridge::toCvCopy(image)->image
                       : cv_bridge::toCvCopy(image, sensor_msgs::image_encodings::MONO8)->image;
  } catch (const cv_bridge::Exception& e) {
    *error = std::string("image conversion failed: ") + e.what();
    return false;
  }
  return true;
}

bool loopUpdateFromMsg(const nav_msgs::Odometry& msg, LoopUpdate* update, std::string* error) {
  if (!poseOf(msg.pose.pose, &update->relative_t, &update->relative_q, error)) return false;
  const double yaw = msg.twist.twist.linear.x, index = msg.twist.twist.linear.y;
  if (!std::isfinite(yaw) || !std::isfinite(index) || index < 0.0) {
    *error = "relative yaw or keyframe index not valid";
    return false;
  }
  update->relative_yaw = yaw;
  update->index = static_cast<int>(std::lround(index));
  return true;
}

nav_msgs::Odometry correctedOdometry(const nav_msgs::Odometry& vio, const Eigen::Vector3d& p,
                                     const Eigen::Quaterniond& q, const Eigen::Quaterniond& q_vio,
                                     const std::string& frame_id, bool twist_in_child_frame) {
  nav_msgs::Odometry out = vio;
  out.header.frame_id = frame_id;
  out.pose.pose = poseMsg(p, q);
  const Eigen::Matrix3d correction = (q * q_vio.conjugate()).toRotationMatrix();
  // Position and rotation errors are both about the world axes: both turn with the correction.
  Eigen::Matrix<double, 6, 6> turn = Eigen::Matrix<double, 6, 6>::Zero();
  turn.topLeftCorner<3, 3>() = correction;
  turn.bottomRightCorner<3, 3>() = correction;
  Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>> covariance(out.pose.covariance.data());
  covariance = (turn * covariance * turn.transpose()).eval();
  if (!twist_in_child_frame) {
    const auto& v = vio.twist.twist.linear;
    const Eigen::Vector3d velocity = correction * Eigen::Vector3d(v.x, v.y, v.z);
    out.twist.twist.linear.x = velocity.x();
    out.twist.twist.linear.y = velocity.y();
    out.twist.twist.linear.z = velocity.z();
    Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>> twist(out.twist.covariance.data());
    twist.topLeftCorner<3, 3>() = (correction * twist.topLeftCorner<3, 3>() * correction.transpose()).eval();
    twist.topRightCorner<3, 3>() = (correction * twist.topRightCorner<3, 3>()).eval();
    twist.bottomLeftCorner<3, 3>() = twist.topRightCorner<3, 3>().transpose();
  }
  return out;
}

geometry_msgs::PoseStamped poseStamped(const Eigen::Vector3d& p, const Eigen::Quaterniond& q,
                                       int64_t stamp_ns, const Eigen::Vector3d& shift,
                                       const std::string& frame_id) {
  geometry_msgs::PoseStamped pose;
  pose.header.stamp = fromNanoseconds(stamp_ns);
  pose.header.frame_id = frame_id;
  pose.pose = poseMsg(p + shift, q);
  return pose;
}

sensor_msgs::PointCloud matchPointsMsg(const LoopConstraint& loop, const GraphKeyframe& current,
                                       const GraphKeyframe& old, const std::string& frame_id) {
  sensor_msgs::PointCloud msg;
  msg.header.stamp = fromNanoseconds(current.stamp_ns);
  msg.header.frame_id = frame_id;
  const size_t n = std::min(loop.old_normalized.size(), loop.current_feature_ids.size());
  for (size_t i = 0; i < n; ++i) {
    geometry_msgs::Point32 p;
    p.x = static_cast<float>(loop.old_normalized[i].x());
    p.y = static_cast<float>(loop.old_normalized[i].y());
    p.z = static_cast<float>(loop.current_feature_ids[i]);
    msg.points.push_back(p);
  }
  sensor_msgs::ChannelFloat32 pose_and_index;
  const Eigen::Quaterniond q = old.q.normalized();
  pose_and_index.values = {static_cast<float>(old.p.x()), static_cast<float>(old.p.y()),
                           static_cast<float>(old.p.z()), static_cast<float>(q.w()),
                           static_cast<float>(q.x()),     static_cast<float>(q.y()),
                           static_cast<float>(q.z()),     static_cast<float>(current.index)};
  msg.channels.push_back(pose_and_index);
  return msg;
}

visualization_msgs::MarkerArray loopEdgeMarkers(const std::vector<GraphKeyframe>& keyframes,
                                                const Eigen::Vector3d& shift,
                                                const std::string& frame_id) {
  visualization_msgs::Marker lines;
  lines.header.frame_id = frame_id;
  lines.header.stamp = keyframes.empty() ? ros::Time() : fromNanoseconds(keyframes.back().stamp_ns);
  lines.ns = "loop_edges";
  lines.id = 0;
  lines.type = visualization_msgs::Marker::LINE_LIST;
  lines.action = visualization_msgs::Marker::ADD;
  lines.pose.orientation.w = 1.0;
  lines.scale.x = 0.02;
  lines.color.g = 1.0f;
  lines.color.a = 1.0f;
  for (const GraphKeyframe& kf : keyframes) {
    if (!kf.has_loop || kf.loop.old_index < 0 ||
        kf.loop.old_index >= static_cast<int>(keyframes.size())) {
      continue;
    }
    lines.points.push_back(pointMsg(keyframes[kf.loop.old_index].p + shift));
    lines.points.push_back(pointMsg(kf.p + shift));
  }
  visualization_msgs::MarkerArray array;
  array.markers.push_back(lines);
  return array;
}


}  // namespace ros_io
}  // namespace pose_graph
