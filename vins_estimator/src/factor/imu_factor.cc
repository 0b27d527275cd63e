#include "vins_estimator/factor/imu_factor.h"

#include "vins_estimator/so3.h"

#include <Eigen/Cholesky>

#include <stdexcept>
#include <string>

namespace vins_estimator {

ImuFactor::ImuFactor(const ImuPreintegration& preintegration) : preintegration_(preintegration) {
  if (!(preintegration_.sumDt() > 0.0)) {
    throw std::invalid_argument("ImuFactor: the preintegrated interval is empty (sum_dt = " +
                                std::to_string(preintegration_.sumDt()) + ")");
  }
  const Eigen::LLT<ImuPreintegration::Matrix15d> covariance_llt(preintegration_.covariance());
  if (covariance_llt.info() != Eigen::Success) {
    throw std::invalid_argument("ImuFactor: preintegrated covariance is not positive definite");
  }
  const ImuPreintegration::Matrix15d information =
      covariance_llt.solve(ImuPreintegration::Matrix15d::Identity());
  const ImuPreintegration::Matrix15d symmetric = 0.5 * (information + information.transpose());
  const Eigen::LLT<ImuPreintegration::Matrix15d> information_llt(symmetric);
  if (information_llt.info() != Eigen::Success) {
    throw std::invalid_argument("ImuFactor: preintegrated information is not positive definite");
  }
  sqrt_information_ = information_llt.matrixL().transpose();
  if (!sqrt_information_.allFinite()) {
    throw std::invalid_argument("ImuFactor: non-finite square-root information");
  }
}

bool ImuFactor::Evaluate(double const* const* parameters, double* residuals,
                         double** jacobians) const {
  using Eigen::Matrix3d;
  using Eigen::Vector3d;
  const Eigen::Map<const Vector3d> Pi(parameters[0]);
  const Eigen::Map<const Eigen::Quaterniond> Qi(parameters[0] + 3);
  const Eigen::Map<const Vector3d> Vi(parameters[1]);
  const Eigen::Map<const Vector3d> Bai(parameters[1] + 3);
  const Eigen::Map<const Vector3d> Bgi(parameters[1] + 6);
  const Eigen::Map<const Vector3d> Pj(parameters[2]);
  const Eigen::Map<const Eigen::Quaterniond> Qj(parameters[2] + 3);
  const Eigen::Map<const Vector3d> Vj(parameters[3]);
  const Eigen::Map<const Vector3d> Baj(parameters[3] + 3);
  const Eigen::Map<const Vector3d> Bgj(parameters[3] + 6);

  const ImuPreintegration& pre = preintegration_;
  const ImuPreintegration::Vector15d r = pre.evaluate(Pi, Qi, Vi, Bai, Bgi, Pj, Qj, Vj, Baj, Bgj);
  Eigen::Map<ImuPreintegration::Vector15d> weighted_residual(residuals);
  weighted_residual = sqrt_information_ * r;
  if (jacobians == nullptr) return true;

  // Quantities of the residual that the Jacobians need (eqs. 160-222, re-derived).
  const double T = pre.sumDt();
  const Vector3d& g = pre.gravity();
  const Vector3d bias_rotation = pre.dqDbg() * (Bgi - pre.linearizedBg());
  const Eigen::Quaterniond corrected_q = pre.correctedDelta(Bai, Bgi).q;
  const Eigen::Quaterniond Qi_inv = Qi.conjugate();
  // n = Qi^-1 Qj and the error m = corrected_q^-1 n, flipped together when m.w() < 0 exactly as
  // evaluate() flips m, so that 2 vec(m) is the small-angle representation.
  Eigen::Quaterniond relative_q = Qi_inv * Qj;
  Eigen::Quaterniond error_q = corrected_q.conjugate() * relative_q;
  if (error_q.w() < 0.0) {
    error_q.coeffs() = -error_q.coeffs();
    relative_q.coeffs() = -relative_q.coeffs();
  }
  const Matrix3d Ri_inv = Qi_inv.toRotationMatrix();
  const Vector3d position_term = Pj - Pi - Vi * T + 0.5 * g * T * T;
  const Vector3d velocity_term = Vj - Vi + g * T;

  using JacobianPose = Eigen::Matrix<double, kImuStateSize, kPoseSize, Eigen::RowMajor>;
  using JacobianSpeedBias = Eigen::Matrix<double, kImuStateSize, kSpeedBiasSize, Eigen::RowMajor>;
  using TangentPose = Eigen::Matrix<double, kImuStateSize, kPoseTangentSize>;

  if (jacobians[0] != nullptr) {
    TangentPose J = TangentPose::Zero();
    J.block<3, 3>(kOffsetP, 0) = -Ri_inv;
    J.block<3, 3>(kOffsetP, 3) = skewSymmetric(Ri_inv * position_term);
    // m = c^-1 (x) [1, -dtheta/2] (x) n  ->  d(2 vec m)/d dtheta = -[L(c^-1) R(n)]_vec.
    const Eigen::Matrix4d M =
        quaternionLeftMatrix(corrected_q.conjugate()) * quaternionRightMatrix(relative_q);
    J.block<3, 3>(kOffsetR, 3) = -M.bottomRightCorner<3, 3>();
    J.block<3, 3>(kOffsetV, 3) = skewSymmetric(Ri_inv * velocity_term);
    Eigen::Map<JacobianPose> out(jacobians[0]);
    // Only the P, R, V rows of J are non-zero.
    out.leftCols<kPoseTangentSize>() = sqrt_information_.leftCols<9>() * J.topRows<9>();
    out.col(kPoseTangentSize).setZero();
  }
  if (jacobians[1] != nullptr) {
    JacobianSpeedBias J = JacobianSpeedBias::Zero();
    J.block<3, 3>(kOffsetP, 0) = -Ri_inv * T;
    J.block<3, 3>(kOffsetP, 3) = -pre.dpDba();
    J.block<3, 3>(kOffsetP, 6) = -pre.dpDbg();
    // c(bg) = delta_q Exp(Jq (bg - bg_lin)): a change e of bg rotates c by Jr(Jq dbg) Jq e on the
    // right, so m = Exp(-that) m and d(2 vec m)/d bg = -[R(m)]_vec Jr Jq.
    J.block<3, 3>(kOffsetR, 6) =
        -quaternionRightVectorBlock(error_q) * rightJacobianSO3(bias_rotation) * pre.dqDbg();
    J.block<3, 3>(kOffsetV, 0) = -Ri_inv;
    J.block<3, 3>(kOffsetV, 3) = -pre.dvDba();
    J.block<3, 3>(kOffsetV, 6) = -pre.dvDbg();
    J.block<3, 3>(kOffsetBa, 3) = -Matrix3d::Identity();
    J.block<3, 3>(kOffsetBg, 6) = -Matrix3d::Identity();
    Eigen::Map<JacobianSpeedBias> out(jacobians[1]);
    out = sqrt_information_ * J;
  }
  if (jacobians[2] != nullptr) {
    TangentPose J = TangentPose::Zero();
    J.block<3, 3>(kOffsetP, 0) = Ri_inv;
    // m (x) [1, dtheta/2]  ->  d(2 vec m)/d dtheta = [L(m)]_vec.
    J.block<3, 3>(kOffsetR, 3) = quaternionLeftVectorBlock(error_q);
    Eigen::Map<JacobianPose> out(jacobians[2]);
    // Only the P, R rows of J are non-zero.
    out.leftCols<kPoseTangentSize>() = sqrt_information_.leftCols<6>() * J.topRows<6>();
    out.col(kPoseTangentSize).setZero();
  }
  if (jacobians[3] != nullptr) {
    JacobianSpeedBias J = JacobianSpeedBias::Zero();
    J.block<3, 3>(kOffsetV, 0) = Ri_inv;
    J.block<3, 3>(kOffsetBa, 3) = Matrix3d::Identity();
    J.block<3, 3>(kOffsetBg, 6) = Matrix3d::Identity();
    Eigen::Map<JacobianSpeedBias> out(jacobians[3]);
    // Only the V, BA, BG rows of J are non-zero.
    out = sqrt_information_.rightCols<9>() * J.bottomRows<9>();
  }
  return true;
}

}  // namespace vins_estimator
