// Factors of a platform at rest (static initialization, initial/standstill.h): the IMU factors
// alone leave the velocity and the gyro bias free when nothing else sees the motion, as no
// feature has a baseline yet. At rest both are known: the velocity is zero, and two rest frames
// have the same pose.
// Pose Jacobians follow the PoseManifold convention (6 tangent columns, zero 7th column).
#pragma once

#include <ceres/sized_cost_function.h>

#include "vins_estimator/state_layout.h"

namespace vins_estimator {

// v / sigma on a speed-bias block [v, ba, bg].
class ZeroVelocityFactor : public ceres::SizedCostFunction<3, kSpeedBiasSize> {
 public:
  explicit ZeroVelocityFactor(double sigma);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  double sigma_;
};

// [(p_j - p_i) / sigma_p, Log(R_i^T R_j) / sigma_theta] between the pose blocks of two frames
// at rest.
class ZeroMotionFactor : public ceres::SizedCostFunction<6, kPoseSize, kPoseSize> {
 public:
  ZeroMotionFactor(double position_sigma, double rotation_sigma);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  double position_sigma_;
  double rotation_sigma_;
};

}  // namespace vins_estimator
