#include "vins_estimator/factor/projection_factor.h"

#include "projection_geometry.h"

namespace vins_estimator {

namespace pg = projection_geometry;

ProjectionFactor::ProjectionFactor(const Eigen::Vector3d& ray_i, const Eigen::Vector3d& ray_j,
                                   const ProjectionOptions& options,
                                   const Eigen::Matrix<double, 2, 3>* lens_jacobian_j)
    : ray_i_(ray_i), ray_j_(ray_j), options_(options) {
  options_.validate();
  pg::validateRay(options_.residual, ray_i_, "ray_i");
  pg::validateRay(options_.residual, ray_j_, "ray_j");
  const pg::ObservationFunction f(options_.residual, ray_j_);
  tangent_basis_ = f.tangentBasis();
  observed_value_ = f(ray_j_, nullptr);
  sqrt_info_ = options_.sqrtInformationAt(ray_j_, tangent_basis_, lens_jacobian_j);
}

bool ProjectionFactor::Evaluate(double const* const* parameters, double* residuals,
                                double** jacobians) const {
  const double inverse_depth = parameters[3][0];
  const Eigen::Vector3d point_camera_i = ray_i_ / inverse_depth;
  const bool need_jacobians = jacobians != nullptr;
  pg::TransferJacobians transfer;
  const Eigen::Vector3d point_camera_j =
      pg::transferFactorPoint(parameters, jacobians, point_camera_i, &transfer);

  const pg::ObservationFunction f(options_.residual, tangent_basis_);
  pg::Matrix23 df;
  const Eigen::Matrix2d& sqrt_info = sqrt_info_;
  Eigen::Map<Eigen::Vector2d> r(residuals);
  r = sqrt_info * (f(point_camera_j, need_jacobians ? &df : nullptr) - observed_value_);
  if (!r.allFinite()) return false;
  if (!need_jacobians) return true;

  const pg::Matrix23 reduce = sqrt_info * df;
  pg::writePoseJacobians(reduce, transfer, jacobians);
  if (jacobians[3] != nullptr) {
    Eigen::Map<Eigen::Vector2d> J(jacobians[3]);
    J =
        reduce * transfer.point_i * (-ray_i_ / (inverse_depth * inverse_depth));
  }
  return true;
}

}  // namespace vins_estimator
