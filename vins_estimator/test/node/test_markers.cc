// The rviz markers both nodes publish: the camera frustum's geometry in the world frame and the
// sphere list.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "vins_estimator/ros_io/markers.h"

namespace vins_estimator {
namespace ros_io {
namespace {

Eigen::Vector3d toEigen(const geometry_msgs::Point& p) { return {p.x, p.y, p.z}; }

TEST(Markers, FrustumIsTheCameraSeenFromTheWorld) {
  // Camera 90 deg about the world's z, 1 m up: its +z (optical axis) stays the world's +z.
  const Eigen::Vector3d p_wc(2.0, -1.0, 1.0);
  const Eigen::Quaterniond q_wc(Eigen::AngleAxisd(M_PI / 2.0, Eigen::Vector3d::UnitZ()));
  FrustumStyle style;
  style.size = 0.5;
  style.aspect = 2.0;
  const visualization_msgs::MarkerArray array =
      cameraFrustumMarkers(p_wc, q_wc, style, ros::Time(5.0));
  ASSERT_EQ(array.markers.size(), 1u);
  const visualization_msgs::Marker& lines = array.markers[0];
  EXPECT_EQ(lines.type, visualization_msgs::Marker::LINE_LIST);
  EXPECT_EQ(lines.header.frame_id, "world");
  // 4 edges from the apex, 4 around the image, 2 for the up triangle; two points each.
  ASSERT_EQ(lines.points.size(), 20u);
  double apex_error = (toEigen(lines.points[0]) - p_wc).norm();
  // The first corner is the image's top-left (-w, -h, d) in the camera frame, h = d / 2, w = 2 h.
  const Eigen::Vector3d top_left = p_wc + q_wc * Eigen::Vector3d(-0.5, -0.25, 0.5);
  const double corner_error = (toEigen(lines.points[1]) - top_left).norm();
  std::cout << "  figure: apex error " << apex_error << " m, corner error " << corner_error
            << " m" << std::endl;
  EXPECT_LT(apex_error, 1e-12);
  EXPECT_LT(corner_error, 1e-12);
  for (const geometry_msgs::Point& point : lines.points) {
    EXPECT_GE(point.z, p_wc.z() - 1e-12);  // nothing behind the camera
  }
}

TEST(Markers, SphereListHoldsEveryPosition) {
  const std::vector<Eigen::Vector3d> positions = {{1, 2, 3}, {-4, 5.5, 0.25}};
  const visualization_msgs::Marker spheres =
      sphereListMarker(positions, "key_poses", 0.05, ros::Time(7.0));
  EXPECT_EQ(spheres.type, visualization_msgs::Marker::SPHERE_LIST);
  EXPECT_EQ(spheres.ns, "key_poses");
  EXPECT_DOUBLE_EQ(spheres.scale.x, 0.05);
  EXPECT_DOUBLE_EQ(spheres.pose.orientation.w, 1.0);
  ASSERT_EQ(spheres.points.size(), positions.size());
  EXPECT_DOUBLE_EQ(spheres.points[1].x, -4.0);
  EXPECT_DOUBLE_EQ(spheres.points[1].y, 5.5);
  EXPECT_DOUBLE_EQ(spheres.points[1].z, 0.25);
}

}  // namespace
}  // namespace ros_io
}  // namespace vins_estimator
