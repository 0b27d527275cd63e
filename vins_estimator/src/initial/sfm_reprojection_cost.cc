#include "vins_estimator/initial/sfm_reprojection_cost.h"

#include "vins_estimator/so3.h"

#include <Eigen/Geometry>
#include <cmath>

namespace vins_estimator {

bool QuaternionRightManifold::Plus(const double* x, const double* delta,
                                   double* x_plus_delta) const {
  Eigen::Map<const Eigen::Quaterniond> q(x);
  Eigen::Map<const Eigen::Vector3d> dtheta(delta);
  Eigen::Map<Eigen::Quaterniond> q_out(x_plus_delta);
  q_out = (q * expQuaternion(dtheta)).normalized();
  return true;
}

bool QuaternionRightManifold::PlusJacobian(const double* /*x*/, double* jacobian) const {
  Eigen::Map<Eigen::Matrix<double, 4, 3, Eigen::RowMajor>> J(jacobian);
  J.setZero();
  J.topRows<3>().setIdentity();
  return true;
}

bool QuaternionRightManifold::Minus(const double* y, const double* x, double* y_minus_x) const {
  Eigen::Map<const Eigen::Quaterniond> qy(y), qx(x);
  Eigen::Map<Eigen::Vector3d> dtheta(y_minus_x);
  dtheta = logQuaternion(qx.conjugate() * qy);
  return true;
}

bool QuaternionRightManifold::MinusJacobian(const double* /*x*/, double* jacobian) const {
  Eigen::Map<Eigen::Matrix<double, 3, 4, Eigen::RowMajor>> J(jacobian);
  J.setZero();
  J.leftCols<3>().setIdentity();
  return true;
}

bool SfmReprojectionCost::Evaluate(double const* const* parameters, double* residuals,
                                   double** jacobians) const {
  Eigen::Map<const Eigen::Quaterniond> q_lc(parameters[0]);
  Eigen::Map<const Eigen::Vector3d> p_lc(parameters[1]);
  Eigen::Map<const Eigen::Vector3d> X_l(parameters[2]);
  const Eigen::Matrix3d R_cl = q_lc.normalized().toRotationMatrix().transpose();
  const Eigen::Vector3d X_c = R_cl * (X_l - p_lc);
  if (!(std::abs(X_c.z()) > 1e-9)) return false;
  const double inv_z = 1.0 / X_c.z();
  Eigen::Map<Eigen::Vector2d> r(residuals);
  r = X_c.head<2>() * inv_z - observed_;
  if (jacobians == nullptr) return true;

  Eigen::Matrix<double, 2, 3> d_r_d_Xc;
  d_r_d_Xc << inv_z, 0.0, -X_c.x() * inv_z * inv_z,  //
      0.0, inv_z, -X_c.y() * inv_z * inv_z;
  if (jacobians[0] != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 2, 4, Eigen::RowMajor>> J(jacobians[0]);
    J.leftCols<3>() = d_r_d_Xc * skewSymmetric(X_c);
    J.col(3).setZero();
  }
  if (jacobians[1] != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> J(jacobians[1]);
    J = -d_r_d_Xc * R_cl;
  }
  if (jacobians[2] != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> J(jacobians[2]);
    J = d_r_d_Xc * R_cl;
  }
  return true;
}

}  // namespace vins_estimator
