// One ground-truth state: the body (IMU) pose in the ground truth's world frame at a time.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace benchmark_publisher {

struct GroundTruthSample {
  double time = 0.0;  // s
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // body to world (Hamilton)
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();               // world frame, m/s
};

// A body pose without time, e.g. an estimated pose.
struct Pose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
};

}  // namespace benchmark_publisher
