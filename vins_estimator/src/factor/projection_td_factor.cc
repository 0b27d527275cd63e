#include "vins_estimator/factor/projection_td_factor.h"

#include "projection_geometry.h"

#include <cmath>
#include <stdexcept>

namespace vins_estimator {

namespace pg = projection_geometry;

namespace {

void validateTiming(const TimedObservation& o, const char* what) {
  if (!o.velocity.allFinite() || !std::isfinite(o.td) || !std::isfinite(o.row_time)) {
    throw std::invalid_argument(std::string("ProjectionTdFactor: non-finite velocity, td or "
                                            "row_time in ") + what);
  }
}

}  // namespace

ProjectionTdFactor::ProjectionTdFactor(const TimedObservation& observation_i,
                                       const TimedObservation& observation_j,
                                       const ProjectionOptions& options)
    : observation_i_(observation_i), observation_j_(observation_j), options_(options) {
  options_.validate();
  pg::validateRay(options_.residual, observation_i_.ray, "observation_i.ray");
  pg::validateRay(options_.residual, observation_j_.ray, "observation_j.ray");
  validateTiming(observation_i_, "observation_i");
  validateTiming(observation_j_, "observation_j");
  tangent_basis_ = pg::ObservationFunction(options_.residual, observation_j_.ray).tangentBasis();
  sqrt_info_ = options_.sqrtInformationAt(
      observation_j_.ray, tangent_basis_,
      observation_j_.lens_jacobian ? &*observation_j_.lens_jacobian : nullptr);
}

bool ProjectionTdFactor::Evaluate(double const* const* parameters, double* residuals,
                                  double** jacobians) const {
  const double inverse_depth = parameters[3][0];
  const double td = parameters[4][0];
  const TimedObservation& oi = observation_i_;
  const TimedObservation& oj = observation_j_;
  // Observations moved to the frames' state times.
  const Eigen::Vector3d ray_i = oi.ray - (td - oi.td + oi.row_time) * oi.velocity;
  const Eigen::Vector3d ray_j = oj.ray - (td - oj.td + oj.row_time) * oj.velocity;
  const Eigen::Vector3d point_camera_i = ray_i / inverse_depth;

  const bool need_jacobians = jacobians != nullptr;
  pg::TransferJacobians transfer;
  const Eigen::Vector3d point_camera_j =
      pg::transferFactorPoint(parameters, jacobians, point_camera_i, &transfer);

  const pg::ObservationFunction f(options_.residual, tangent_basis_);
  pg::Matrix23 df_point, df_observed;
  const Eigen::Matrix2d& sqrt_info = sqrt_info_;
  Eigen::Map<Eigen::Vector2d> r(residuals);
  r = sqrt_info * (f(point_camera_j, need_jacobians ? &df_point : nullptr) -
                   f(ray_j, need_jacobians ? &df_observed : nullptr));
  if (!r.allFinite()) return false;
  if (!need_jacobians) return true;

  const pg::Matrix23 reduce = sqrt_info * df_point;
  pg::writePoseJacobians(reduce, transfer, jacobians);
  const pg::Matrix23 reduce_point_i = reduce * transfer.point_i;
  if (jacobians[3] != nullptr) {
    Eigen::Map<Eigen::Vector2d> J(jacobians[3]);
    J =
        reduce_point_i * (-ray_i / (inverse_depth * inverse_depth));
  }
  if (jacobians[4] != nullptr) {
    // d ray_i / d td = -v_i (scaled by 1/lambda into the point), d ray_j / d td = -v_j.
    Eigen::Map<Eigen::Vector2d> J(jacobians[4]);
    J =
        reduce_point_i * (-oi.velocity / inverse_depth) + sqrt_info * df_observed * oj.velocity;
  }
  return true;
}

}  // namespace vins_estimator
