// IMU factor (paper VI-B, notes 5.3): the 15-dim preintegration residual of eq. (158) between two
// frames, weighted by the square-root information of the preintegrated covariance.
// Parameter blocks: pose_i [p, q](7), speed_bias_i [v, ba, bg](9), pose_j(7), speed_bias_j(9).
// Pose Jacobians follow the PoseManifold convention (6 tangent columns, zero 7th column).
#pragma once

#include "vins_estimator/imu_preintegration.h"
#include "vins_estimator/state_layout.h"

#include <ceres/sized_cost_function.h>

namespace vins_estimator {

class ImuFactor : public ceres::SizedCostFunction<kImuStateSize, kPoseSize, kSpeedBiasSize,
                                                  kPoseSize, kSpeedBiasSize> {
 public:
  // Keeps its own copy of the preintegration (immutable, so Evaluate is thread-safe and the
  // factor outlives the estimator's window shifts). Throws std::invalid_argument when the
  // interval is empty or its covariance is not positive definite.
  explicit ImuFactor(const ImuPreintegration& preintegration);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  const ImuPreintegration& preintegration() const { return preintegration_; }
  // Upper-triangular L^T with P^-1 = L L^T (eq. 223): residual = sqrt_information * r.
  const ImuPreintegration::Matrix15d& sqrtInformation() const { return sqrt_information_; }

 private:
  ImuPreintegration preintegration_;
  ImuPreintegration::Matrix15d sqrt_information_;
};

}  // namespace vins_estimator
