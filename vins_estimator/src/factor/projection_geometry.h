// Shared math of the projection factors (private to the package): moving a point from camera i
// to camera j through the body poses and the extrinsic, and the two observation residuals.
#pragma once

#include "vins_estimator/factor/projection_options.h"
#include "vins_estimator/state_layout.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace vins_estimator {
namespace projection_geometry {

using Matrix36 = Eigen::Matrix<double, 3, kPoseTangentSize>;
using Matrix23 = Eigen::Matrix<double, 2, 3>;

// d p_cj / d(tangent of pose_i, pose_j, extrinsic) and d p_cj / d p_ci.
struct TransferJacobians {
  // Set by the caller: false skips the extrinsic block (constant in most configurations).
  bool with_extrinsic = true;
  Matrix36 pose_i;
  Matrix36 pose_j;
  Matrix36 extrinsic;  // untouched unless with_extrinsic
  Eigen::Matrix3d point_i;
};

// p_cj = R_bc^T (R_j^T (R_i (R_bc p_ci + t_bc) + P_i - P_j) - t_bc)   (paper eq. 17).
// Pose blocks are [p, q(x y z w)]; `jacobians` may be null.
Eigen::Vector3d transferPoint(const double* pose_i, const double* pose_j, const double* extrinsic,
                              const Eigen::Vector3d& point_camera_i,
                              TransferJacobians* jacobians);

// transferPoint for a projection factor, whose parameters[0..2] are pose_i, pose_j and the
// extrinsic: fills `transfer` only when the caller asked for Jacobians, and the extrinsic's only
// when its block is wanted (it is constant in most configurations).
inline Eigen::Vector3d transferFactorPoint(double const* const* parameters, double** jacobians,
                                           const Eigen::Vector3d& point_camera_i,
                                           TransferJacobians* transfer) {
  transfer->with_extrinsic = jacobians != nullptr && jacobians[2] != nullptr;
  return transferPoint(parameters[0], parameters[1], parameters[2], point_camera_i,
                       jacobians != nullptr ? transfer : nullptr);
}

// The observation function f of the residual r = f(p_cj) - f(observed):
// unit sphere: f(x) = B x / |x| with B the 2x3 tangent basis of the observed bearing (fixed at
// construction); normalized plane: f(x) = (x/z, y/z).
class ObservationFunction {
 public:
  ObservationFunction(ProjectionResidual type, const Eigen::Vector3d& observed_ray);
  // With a tangent basis computed before (cheap: what Evaluate() uses).
  ObservationFunction(ProjectionResidual type, const Matrix23& tangent_basis)
      : type_(type), tangent_basis_(tangent_basis) {}
  // Returns f(x); when `jacobian` is set, also df/dx (2x3). Non-finite when x is degenerate
  // (zero vector, or z = 0 on the plane).
  Eigen::Vector2d operator()(const Eigen::Vector3d& x, Matrix23* jacobian) const;
  const Matrix23& tangentBasis() const { return tangent_basis_; }

 private:
  ProjectionResidual type_;
  Matrix23 tangent_basis_;
};

// Orthonormal basis (rows) of the plane orthogonal to `bearing` (normalized internally).
Matrix23 makeTangentBasis(const Eigen::Vector3d& bearing);

// Fills the Jacobians of the three pose blocks (pose_i, pose_j, extrinsic; PoseManifold
// convention: 6 tangent columns, zero 7th) from d residual / d point_j (`reduce`, 2x3) and the
// transfer Jacobians. Null entries of `jacobians` are skipped.
void writePoseJacobians(const Matrix23& reduce, const TransferJacobians& transfer,
                        double** jacobians);

// Throws std::invalid_argument when `ray` is not finite, is zero, or (normalized-plane residual)
// does not point in front of the camera.
void validateRay(ProjectionResidual type, const Eigen::Vector3d& ray, const char* what);

}  // namespace projection_geometry
}  // namespace vins_estimator
