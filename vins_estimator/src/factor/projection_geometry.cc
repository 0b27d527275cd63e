#include "projection_geometry.h"

#include "vins_estimator/so3.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace vins_estimator {
namespace projection_geometry {

Eigen::Vector3d transferPoint(const double* pose_i, const double* pose_j, const double* extrinsic,
                              const Eigen::Vector3d& point_camera_i,
                              TransferJacobians* jacobians) {
  const Eigen::Map<const Eigen::Vector3d> Pi(pose_i), Pj(pose_j), t_bc(extrinsic);
  const Eigen::Map<const Eigen::Quaterniond> Qi(pose_i + 3), Qj(pose_j + 3), q_bc(extrinsic + 3);
  const Eigen::Vector3d point_body_i = q_bc * point_camera_i + t_bc;
  const Eigen::Vector3d point_world = Qi * point_body_i + Pi;
  const Eigen::Vector3d point_body_j = Qj.conjugate() * (point_world - Pj);
  const Eigen::Vector3d point_camera_j = q_bc.conjugate() * (point_body_j - t_bc);
  if (jacobians == nullptr) return point_camera_j;

  // Right perturbations R Exp(d): d(R x)/dd = -R [x]x, d(R^T x)/dd = [R^T x]x.
  const Eigen::Matrix3d Ri = Qi.toRotationMatrix();
  const Eigen::Matrix3d Rj_T = Qj.conjugate().toRotationMatrix();
  const Eigen::Matrix3d R_bc = q_bc.toRotationMatrix();
  const Eigen::Matrix3d R_cb = R_bc.transpose();
  const Eigen::Matrix3d camj_from_world = R_cb * Rj_T;
  const Eigen::Matrix3d camj_from_bodyi = camj_from_world * Ri;
  jacobians->pose_i.leftCols<3>() = camj_from_world;
  jacobians->pose_i.rightCols<3>() = -camj_from_bodyi * skewSymmetric(point_body_i);
  jacobians->pose_j.leftCols<3>() = -camj_from_world;
  jacobians->pose_j.rightCols<3>() = R_cb * skewSymmetric(point_body_j);
  jacobians->point_i = camj_from_bodyi * R_bc;
  if (jacobians->with_extrinsic) {
    jacobians->extrinsic.leftCols<3>() = camj_from_bodyi - R_cb;
    jacobians->extrinsic.rightCols<3>() =
        -jacobians->point_i * skewSymmetric(point_camera_i) + skewSymmetric(point_camera_j);
  }
  return point_camera_j;
}

Matrix23 makeTangentBasis(const Eigen::Vector3d& bearing) {
  const Eigen::Vector3d b = bearing.normalized();
  // Start from the coordinate axis least aligned with b, for a well-conditioned projection.
  Eigen::Index axis = 0;
  b.cwiseAbs().minCoeff(&axis);
  const Eigen::Vector3d e = Eigen::Vector3d::Unit(axis);
  const Eigen::Vector3d b1 = (e - b * b.dot(e)).normalized();
  const Eigen::Vector3d b2 = b.cross(b1);
  Matrix23 basis;
  basis.row(0) = b1.transpose();
  basis.row(1) = b2.transpose();
  return basis;
}

ObservationFunction::ObservationFunction(ProjectionResidual type,
                                         const Eigen::Vector3d& observed_ray)
    : type_(type), tangent_basis_(Matrix23::Zero()) {
  if (type_ == ProjectionResidual::kUnitSphere) tangent_basis_ = makeTangentBasis(observed_ray);
}

Eigen::Vector2d ObservationFunction::operator()(const Eigen::Vector3d& x,
                                                Matrix23* jacobian) const {
  if (type_ == ProjectionResidual::kUnitSphere) {
    const double norm = x.norm();
    const Eigen::Vector3d unit = x / norm;
    if (jacobian != nullptr) {
      // d(x/|x|)/dx = (I - u u^T) / |x|.
      *jacobian = tangent_basis_ *
                  ((Eigen::Matrix3d::Identity() - unit * unit.transpose()) / norm);
    }
    return tangent_basis_ * unit;
  }
  const double inv_z = 1.0 / x.z();
  if (jacobian != nullptr) {
    *jacobian << inv_z, 0.0, -x.x() * inv_z * inv_z,  //
        0.0, inv_z, -x.y() * inv_z * inv_z;
  }
  return Eigen::Vector2d(x.x() * inv_z, x.y() * inv_z);
}

void validateRay(ProjectionResidual type, const Eigen::Vector3d& ray, const char* what) {
  if (!ray.allFinite() || !(ray.norm() > 0.0)) {
    throw std::invalid_argument(std::string("projection factor: ") + what +
                                " must be a finite, non-zero ray");
  }
  if (type == ProjectionResidual::kNormalizedPlane && !(ray.z() > 0.0)) {
    throw std::invalid_argument(std::string("projection factor: ") + what +
                                " must have z > 0 for the normalized-plane residual");
  }
}

void writePoseJacobians(const Matrix23& reduce, const TransferJacobians& transfer,
                        double** jacobians) {
  using JacobianPose = Eigen::Matrix<double, 2, kPoseSize, Eigen::RowMajor>;
  const Matrix36* pose_blocks[3] = {&transfer.pose_i, &transfer.pose_j, &transfer.extrinsic};
  for (int k = 0; k < 3; ++k) {
    if (jacobians[k] == nullptr) continue;
    Eigen::Map<JacobianPose> J(jacobians[k]);
    J.leftCols<kPoseTangentSize>() = reduce * *pose_blocks[k];
    J.col(kPoseTangentSize).setZero();
  }
}

}  // namespace projection_geometry
}  // namespace vins_estimator
