// The state of the body (IMU) frame at one instant, in the world frame: what a sliding-window
// slot holds and what the estimator reports. The rotation is a matrix because the window's
// propagation and factors work on matrices; outputs take orientation(), the unit quaternion.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace vins_estimator {

struct BodyState {
  double timestamp = 0.0;  // s, IMU clock (image stamp + td)
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // body -> world
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  Eigen::Vector3d ba = Eigen::Vector3d::Zero();
  Eigen::Vector3d bg = Eigen::Vector3d::Zero();

  Eigen::Quaterniond orientation() const { return Eigen::Quaterniond(R).normalized(); }
};

}  // namespace vins_estimator
