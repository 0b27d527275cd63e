#include "vins_estimator/factor/standstill_factor.h"

#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>

#include "vins_estimator/so3.h"

namespace vins_estimator {

namespace {
void requirePositive(double sigma, const char* what) {
  if (!std::isfinite(sigma) || sigma <= 0.0) {
    throw std::invalid_argument(std::string(what) + " must be finite and > 0");
  }
}
}  // namespace

ZeroVelocityFactor::ZeroVelocityFactor(double sigma) : sigma_(sigma) {
  requirePositive(sigma, "ZeroVelocityFactor: sigma");
}

bool ZeroVelocityFactor::Evaluate(double const* const* parameters, double* residuals,
                                  double** jacobians) const {
  Eigen::Map<Eigen::Vector3d> r(residuals);
  r = Eigen::Map<const Eigen::Vector3d>(parameters[0]) / sigma_;
  if (jacobians && jacobians[0]) {
    Eigen::Map<Eigen::Matrix<double, 3, kSpeedBiasSize, Eigen::RowMajor>> J(jacobians[0]);
    J.setZero();
    J.leftCols<3>().diagonal().setConstant(1.0 / sigma_);
  }
  return true;
}

ZeroMotionFactor::ZeroMotionFactor(double position_sigma, double rotation_sigma)
    : position_sigma_(position_sigma), rotation_sigma_(rotation_sigma) {
  requirePositive(position_sigma, "ZeroMotionFactor: position_sigma");
  requirePositive(rotation_sigma, "ZeroMotionFactor: rotation_sigma");
}

bool ZeroMotionFactor::Evaluate(double const* const* parameters, double* residuals,
                                double** jacobians) const {
  const Eigen::Map<const Eigen::Vector3d> p_i(parameters[0]);
  const Eigen::Map<const Eigen::Quaterniond> q_i(parameters[0] + 3);
  const Eigen::Map<const Eigen::Vector3d> p_j(parameters[1]);
  const Eigen::Map<const Eigen::Quaterniond> q_j(parameters[1] + 3);
  const Eigen::Quaterniond relative = q_i.normalized().conjugate() * q_j.normalized();
  const Eigen::Vector3d phi = logQuaternion(relative);
  Eigen::Map<Eigen::Matrix<double, 6, 1>> r(residuals);
  r.head<3>() = (p_j - p_i) / position_sigma_;
  r.tail<3>() = phi / rotation_sigma_;
  if (!jacobians) return true;
  // Right perturbations R Exp(d): dphi/dd_j = Jr^-1(phi), dphi/dd_i = -Jr^-1(phi) R_rel^T.
  const Eigen::Matrix3d Jr_inv = inverseRightJacobianSO3(phi);
  for (int b = 0; b < 2; ++b) {
    if (!jacobians[b]) continue;
    Eigen::Map<Eigen::Matrix<double, 6, kPoseSize, Eigen::RowMajor>> J(jacobians[b]);
    J.setZero();
    const double sign = b == 0 ? -1.0 : 1.0;
    J.block<3, 3>(0, 0).diagonal().setConstant(sign / position_sigma_);
    J.block<3, 3>(3, 3) = (b == 0 ? Eigen::Matrix3d(-Jr_inv * relative.toRotationMatrix().transpose())
                                  : Jr_inv) /
                          rotation_sigma_;
  }
  return true;
}

}  // namespace vins_estimator
