// Visual factor (paper VI-C, eq. 17; notes 5.4): a feature first observed in camera i with
// inverse depth lambda, re-observed in camera j.
// Parameter blocks: pose_i(7), pose_j(7), extrinsic T_bc [t_bc, q_bc](7), inverse depth(1).
// The point in camera i is ray_i / lambda; with normalized-plane rays (x, y, 1) (what the feature
// tracker publishes) lambda is the inverse z-depth, with unit rays the inverse distance.
// Residual (2): sqrt_info * (f(p_cj) - f(ray_j)), f the unit-sphere tangent-plane or the
// normalized-plane observation, sqrt_info uniform or the lens' at ray_j (ProjectionOptions).
// Pose-block Jacobians follow the PoseManifold convention (6 tangent columns, zero 7th column).
#pragma once

#include "vins_estimator/factor/projection_options.h"
#include "vins_estimator/state_layout.h"

#include <ceres/sized_cost_function.h>

#include <Eigen/Core>

namespace vins_estimator {

class ProjectionFactor
    : public ceres::SizedCostFunction<2, kPoseSize, kPoseSize, kPoseSize, kInverseDepthSize> {
 public:
  // Throws std::invalid_argument on non-finite / zero rays or invalid options.
  // `lens_jacobian_j`: options.lens->unitRayJacobian(ray_j) when computed before (else it is
  // computed here when options.lens is set).
  ProjectionFactor(const Eigen::Vector3d& ray_i, const Eigen::Vector3d& ray_j,
                   const ProjectionOptions& options = ProjectionOptions(),
                   const Eigen::Matrix<double, 2, 3>* lens_jacobian_j = nullptr);

  // Returns false (Ceres rejects the step) when the transferred point is degenerate.
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  const Eigen::Vector3d& rayI() const { return ray_i_; }
  const Eigen::Vector3d& rayJ() const { return ray_j_; }
  const ProjectionOptions& options() const { return options_; }
  // Rows: the unit-sphere residual's local coordinates at ray_j (zero for the plane residual).
  const Eigen::Matrix<double, 2, 3>& tangentBasis() const { return tangent_basis_; }
  const Eigen::Matrix2d& sqrtInformation() const { return sqrt_info_; }

 private:
  Eigen::Vector3d ray_i_, ray_j_;
  ProjectionOptions options_;
  Eigen::Matrix<double, 2, 3> tangent_basis_;  // unit sphere only
  Eigen::Matrix2d sqrt_info_;                  // options_.sqrtInformationAt(ray_j)
  Eigen::Vector2d observed_value_;             // f(ray_j)
};

}  // namespace vins_estimator
