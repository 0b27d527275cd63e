// A prior on the distance between two frames' positions: the scale information an
// initialization gathered before its window (initial/sfm_trail.h), which the window's own
// factors cannot hold when they leave the scale poorly observable.
// Pose Jacobians follow the PoseManifold convention (6 tangent columns, zero 7th column).
#pragma once

#include <ceres/sized_cost_function.h>

#include "vins_estimator/state_layout.h"

namespace vins_estimator {

// (|p_b - p_a| - distance) / sigma on the pose blocks of frames a and b.
class DistancePriorFactor : public ceres::SizedCostFunction<1, kPoseSize, kPoseSize> {
 public:
  // Throws std::invalid_argument unless distance and sigma are finite and > 0.
  DistancePriorFactor(double distance, double sigma);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  double distance_;
  double sigma_;
};

}  // namespace vins_estimator
