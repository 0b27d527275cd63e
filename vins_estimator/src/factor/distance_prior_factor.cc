#include "vins_estimator/factor/distance_prior_factor.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Core>

namespace vins_estimator {

DistancePriorFactor::DistancePriorFactor(double distance, double sigma)
    : distance_(distance), sigma_(sigma) {
  if (!std::isfinite(distance) || distance <= 0.0) {
    throw std::invalid_argument("DistancePriorFactor: distance must be finite and > 0, got " +
                                std::to_string(distance));
  }
  if (!std::isfinite(sigma) || sigma <= 0.0) {
    throw std::invalid_argument("DistancePriorFactor: sigma must be finite and > 0, got " +
                                std::to_string(sigma));
  }
}

bool DistancePriorFactor::Evaluate(double const* const* parameters, double* residuals,
                                   double** jacobians) const {
  const Eigen::Map<const Eigen::Vector3d> p_a(parameters[0]);
  const Eigen::Map<const Eigen::Vector3d> p_b(parameters[1]);
  const Eigen::Vector3d delta = p_b - p_a;
  const double length = delta.norm();
  residuals[0] = (length - distance_) / sigma_;
  if (!jacobians) return true;
  // The direction is undefined where the frames coincide: no gradient there (the solve starts
  // at the distance, far from it).
  const Eigen::Vector3d direction =
      length > 0.0 ? Eigen::Vector3d(delta / length) : Eigen::Vector3d::Zero();
  for (int b = 0; b < 2; ++b) {
    if (!jacobians[b]) continue;
    Eigen::Map<Eigen::Matrix<double, 1, kPoseSize, Eigen::RowMajor>> J(jacobians[b]);
    J.setZero();
    J.leftCols<3>() = (b == 0 ? -direction : direction).transpose() / sigma_;
  }
  return true;
}

}  // namespace vins_estimator
