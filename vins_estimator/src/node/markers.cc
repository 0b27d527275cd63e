#include "vins_estimator/ros_io/markers.h"

#include <algorithm>
#include <array>

namespace vins_estimator {
namespace ros_io {

visualization_msgs::MarkerArray cameraFrustumMarkers(const Eigen::Vector3d& p_wc,
                                                     const Eigen::Quaterniond& q_wc,
                                                     const FrustumStyle& style,
                                                     const ros::Time& stamp,
                                                     const std::string& frame_id) {
  const double depth = style.size;
  const double half_height = 0.5 * depth;
  const double half_width = half_height * (style.aspect > 0.0 ? style.aspect : 1.0);
  // Camera frame: x right, y down, z forward. Corners: top-left, top-right, bottom-right, bottom-left.
  const std::array<Eigen::Vector3d, 4> corners = {
      Eigen::Vector3d(-half_width, -half_height, depth),
      Eigen::Vector3d(half_width, -half_height, depth),
      Eigen::Vector3d(half_width, half_height, depth),
      Eigen::Vector3d(-half_width, half_height, depth)};
  const Eigen::Vector3d apex = Eigen::Vector3d::Zero();
  const Eigen::Vector3d up_tip(0.0, -half_height * 1.5, depth);
  const Eigen::Vector3d up_left(-0.3 * half_width, -half_height, depth);
  const Eigen::Vector3d up_right(0.3 * half_width, -half_height, depth);

  visualization_msgs::Marker lines;
  lines.header.stamp = stamp;
  lines.header.frame_id = frame_id;
  lines.ns = "camera_pose_visual";
  lines.id = 0;
  lines.type = visualization_msgs::Marker::LINE_LIST;
  lines.action = visualization_msgs::Marker::ADD;
  lines.pose.orientation.w = 1.0;
  lines.scale.x = std::max(0.002, 0.03 * depth);
  lines.color.r = style.r;
  lines.color.g = style.g;
  lines.color.b = style.b;
  lines.color.a = style.a;
  const Eigen::Quaterniond q = q_wc.normalized();
  const auto add_segment = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    for (const Eigen::Vector3d* c : {&a, &b}) {
      const Eigen::Vector3d w = p_wc + q * (*c);
      geometry_msgs::Point point;
      point.x = w.x();
      point.y = w.y();
      point.z = w.z();
      lines.points.push_back(point);
    }
  };
  for (size_t i = 0; i < corners.size(); ++i) {
    add_segment(apex, corners[i]);
    add_segment(corners[i], corners[(i + 1) % corners.size()]);
  }
  add_segment(up_left, up_tip);
  add_segment(up_tip, up_right);

  visualization_msgs::MarkerArray markers;
  markers.markers.push_back(std::move(lines));
  return markers;
}

visualization_msgs::Marker sphereListMarker(const std::vector<Eigen::Vector3d>& positions,
                                            const std::string& ns, double diameter,
                                            const ros::Time& stamp, const std::string& frame_id) {
  visualization_msgs::Marker spheres;
  spheres.header.stamp = stamp;
  spheres.header.frame_id = frame_id;
  spheres.ns = ns;
  spheres.id = 0;
  spheres.type = visualization_msgs::Marker::SPHERE_LIST;
  spheres.action = visualization_msgs::Marker::ADD;
  spheres.pose.orientation.w = 1.0;
  spheres.scale.x = spheres.scale.y = spheres.scale.z = diameter;
  spheres.color.r = 1.0f;
  spheres.color.a = 1.0f;
  for (const Eigen::Vector3d& p : positions) {
    geometry_msgs::Point point;
    point.x = p.x();
    point.y = p.y();
    point.z = p.z();
    spheres.points.push_back(point);
  }
  return spheres;
}

}  // namespace ros_io
}  // namespace vins_estimator
