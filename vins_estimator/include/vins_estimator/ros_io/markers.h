// rviz markers both nodes publish: a camera as a wire-frame frustum (apex at the optical centre,
// looking along the camera's +z) with a small triangle on the image's top edge so up and down
// can be told apart, and a list of positions as spheres.
#pragma once

#include <ros/time.h>
#include <visualization_msgs/Marker.h>
#include <visualization_msgs/MarkerArray.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace vins_estimator {
namespace ros_io {

struct FrustumStyle {
  double size = 0.4;          // depth of the frustum (m): the config's visualize_camera_size
  double aspect = 752.0 / 480.0;  // image width / height
  float r = 0.0f, g = 1.0f, b = 0.0f, a = 1.0f;
};

// A MarkerArray with one LINE_LIST marker (namespace "camera_pose_visual", id 0) in `frame_id`
// for a camera at position p_wc, orientation q_wc (camera -> world).
visualization_msgs::MarkerArray cameraFrustumMarkers(const Eigen::Vector3d& p_wc,
                                                     const Eigen::Quaterniond& q_wc,
                                                     const FrustumStyle& style,
                                                     const ros::Time& stamp,
                                                     const std::string& frame_id = "world");

// One red SPHERE_LIST marker (id 0, namespace `ns`) in the world frame, spheres of `diameter` m.
visualization_msgs::Marker sphereListMarker(const std::vector<Eigen::Vector3d>& positions,
                                            const std::string& ns, double diameter,
                                            const ros::Time& stamp,
                                            const std::string& frame_id = "world");

}  // namespace ros_io
}  // namespace vins_estimator
