// Residuals of the 4-DOF pose graph (paper section VIII-B) and the yaw manifold.
//
// An edge i -> j (i older) measures the position of j in frame i and the yaw difference:
//   r_t   = R(yaw_i, pitch_i, roll_i)^T (t_j - t_i) - t_ij        (metres)
//   r_yaw = wrap(yaw_j - yaw_i - yaw_ij) * kYawResidualWeight
// pitch_i and roll_i come from the VIO and stay fixed. The weighting is the original's: its yaw
// residual is in degrees divided by 10, i.e. 1 degree of yaw weighs as much as 0.1 m.
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>

#include "pose_graph/yaw_pitch_roll.h"

namespace pose_graph {

constexpr double kYawResidualWeight = 180.0 / M_PI / 10.0;  // per radian

struct FourDofEdgeMeasurement {
  Eigen::Vector3d relative_t = Eigen::Vector3d::Zero();  // t_j in frame i
  double relative_yaw = 0.0;                              // rad
  double pitch_i = 0.0, roll_i = 0.0;                     // rad, of the older frame (VIO)
};

// Parameter blocks: yaw_i [1], t_i [3], yaw_j [1], t_j [3].
class FourDofEdgeResidual {
 public:
  explicit FourDofEdgeResidual(const FourDofEdgeMeasurement& m) : m_(m) {}

  template <typename T>
  bool operator()(const T* yaw_i, const T* t_i, const T* yaw_j, const T* t_j, T* residual) const {
    T R_i[9];
    yawPitchRollToRotation(yaw_i[0], T(m_.pitch_i), T(m_.roll_i), R_i);
    const T d[3] = {t_j[0] - t_i[0], t_j[1] - t_i[1], t_j[2] - t_i[2]};
    // R_i^T d: row-major R_i, so column k of R_i is (R_i[k], R_i[3+k], R_i[6+k]).
    for (int k = 0; k < 3; ++k) {
      residual[k] = R_i[k] * d[0] + R_i[3 + k] * d[1] + R_i[6 + k] * d[2] - T(m_.relative_t[k]);
    }
    residual[3] = wrapAngle(yaw_j[0] - yaw_i[0] - T(m_.relative_yaw)) * T(kYawResidualWeight);
    return true;
  }

  static ceres::CostFunction* create(const FourDofEdgeMeasurement& m) {
    return new ceres::AutoDiffCostFunction<FourDofEdgeResidual, 4, 1, 3, 1, 3>(
        new FourDofEdgeResidual(m));
  }

 private:
  FourDofEdgeMeasurement m_;
};

// A yaw angle kept in (-pi, pi]: x (+) delta = wrap(x + delta).
class YawManifold : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 1; }
  int TangentSize() const override { return 1; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override {
    x_plus_delta[0] = wrapAngle(x[0] + delta[0]);
    return true;
  }
  bool PlusJacobian(const double* /*x*/, double* jacobian) const override {
    jacobian[0] = 1.0;
    return true;
  }
  bool Minus(const double* y, const double* x, double* y_minus_x) const override {
    y_minus_x[0] = wrapAngle(y[0] - x[0]);
    return true;
  }
  bool MinusJacobian(const double* /*x*/, double* jacobian) const override {
    jacobian[0] = 1.0;
    return true;
  }
};

}  // namespace pose_graph
