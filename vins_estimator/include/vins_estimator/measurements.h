// Sensor inputs of the estimator, free of ROS message types.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace vins_estimator {

struct ImuSample {
  double t = 0.0;                                   // s, IMU clock
  Eigen::Vector3d acc = Eigen::Vector3d::Zero();    // specific force (m/s^2): +g up at rest
  Eigen::Vector3d gyr = Eigen::Vector3d::Zero();    // angular rate (rad/s)
  // > 0: the interval ending at this sample lies in a gap of the IMU stream this long (s), bridged
  // by interpolating its two ends (MeasurementBuffer); the preintegration inflates its covariance.
  double bridged_gap = 0.0;
};

// One feature's measurement in one image.
struct FeatureMeasurement {
  Eigen::Vector3d normalized = Eigen::Vector3d::UnitZ();  // undistorted (x, y, 1)
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();        // distorted pixel (u, v)
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();     // on the normalized plane (1/s)
};

// One tracked feature of an image, as the feature tracker publishes it.
struct FeaturePoint : FeatureMeasurement {
  int id = -1;
};

struct FeatureFrame {
  double timestamp = 0.0;  // s, camera clock (the IMU clock is timestamp + td)
  std::vector<FeaturePoint> points;
};

// A feature frame with the IMU samples that lead up to it: `imu` starts at the previous frame's
// time and ends exactly at this frame's time (+ td), the end samples interpolated.
struct SynchronizedMeasurement {
  std::vector<ImuSample> imu;
  FeatureFrame frame;
};

}  // namespace vins_estimator
