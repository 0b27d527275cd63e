// Visual factor with online camera-IMU time offset td (the original's temporal calibration).
// A feature's image position moves with its measured image-plane velocity, so the observation at
// the frame's state time is ray - (td - td_obs + row_time) * velocity, where td_obs is the offset
// in use when the frame was stamped and row_time the rolling-shutter read-out delay of the
// feature's row (0 for a global shutter).
// Parameter blocks: pose_i(7), pose_j(7), extrinsic(7), inverse depth(1), td(1).
// The unit-sphere tangent basis is taken at the observed ray of camera j as published (td_obs).
#pragma once

#include "vins_estimator/factor/projection_options.h"
#include "vins_estimator/state_layout.h"

#include <ceres/sized_cost_function.h>

#include <Eigen/Core>
#include <optional>

namespace vins_estimator {

struct TimedObservation {
  Eigen::Vector3d ray = Eigen::Vector3d::UnitZ();    // normalized-plane point (x, y, 1) or ray
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // d ray / dt (1/s), z = 0 on the plane
  double td = 0.0;        // time offset (s) used when this frame was stamped
  double row_time = 0.0;  // rolling shutter: read-out time * row / image height (s); 0 = global
  // ProjectionOptions::lens->unitRayJacobian(ray) when computed before (observation j only).
  std::optional<Eigen::Matrix<double, 2, 3>> lens_jacobian;
};

class ProjectionTdFactor
    : public ceres::SizedCostFunction<2, kPoseSize, kPoseSize, kPoseSize, kInverseDepthSize,
                                      kTimeOffsetSize> {
 public:
  // Throws std::invalid_argument on non-finite input or invalid options.
  ProjectionTdFactor(const TimedObservation& observation_i, const TimedObservation& observation_j,
                     const ProjectionOptions& options = ProjectionOptions());

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  const TimedObservation& observationI() const { return observation_i_; }
  const TimedObservation& observationJ() const { return observation_j_; }

 private:
  TimedObservation observation_i_, observation_j_;
  ProjectionOptions options_;
  Eigen::Matrix<double, 2, 3> tangent_basis_;
  Eigen::Matrix2d sqrt_info_;  // options_.sqrtInformationAt(observation_j.ray)
};

}  // namespace vins_estimator
