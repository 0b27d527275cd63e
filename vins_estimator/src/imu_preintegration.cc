#include "vins_estimator/imu_preintegration.h"

#include "vins_estimator/so3.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace vins_estimator {

namespace {

void requireFinite(const Eigen::Vector3d& v, const char* what) {
  if (!v.allFinite()) {
    throw std::invalid_argument(std::string("ImuPreintegration: non-finite ") + what);
  }
}

}  // namespace

BridgedGapError bridgedGapError(double gap) {
  gap = std::min(gap, kBridgedGapModelLimit);
  BridgedGapError e;
  e.rotation = 0.2 * gap;
  e.velocity = 1.15 * (gap + gap * gap);
  e.position = 0.5 * gap * gap * (1.0 + gap);
  return e;
}

ImuPreintegration::ImuPreintegration(const Eigen::Vector3d& acc_0, const Eigen::Vector3d& gyr_0,
                                     const Eigen::Vector3d& linearized_ba,
                                     const Eigen::Vector3d& linearized_bg, const ImuNoise& noise,
                                     const Eigen::Vector3d& gravity)
    : noise_(noise),
      gravity_(gravity),
      first_acc_(acc_0),
      first_gyr_(gyr_0),
      linearized_ba_(linearized_ba),
      linearized_bg_(linearized_bg) {
  noise_.validate();
  requireFinite(acc_0, "first accelerometer sample");
  requireFinite(gyr_0, "first gyroscope sample");
  requireFinite(linearized_ba, "accelerometer bias");
  requireFinite(linearized_bg, "gyroscope bias");
  requireFinite(gravity, "gravity");
  const double acc_var = noise_.acc_n * noise_.acc_n;
  const double gyr_var = noise_.gyr_n * noise_.gyr_n;
  noise_variances_ << Eigen::Vector3d::Constant(acc_var), Eigen::Vector3d::Constant(gyr_var),
      Eigen::Vector3d::Constant(acc_var), Eigen::Vector3d::Constant(gyr_var),
      Eigen::Vector3d::Constant(noise_.acc_w * noise_.acc_w),
      Eigen::Vector3d::Constant(noise_.gyr_w * noise_.gyr_w);
  reset();
}

void ImuPreintegration::reset() {
  acc_0_ = first_acc_;
  gyr_0_ = first_gyr_;
  sum_dt_ = 0.0;
  delta_p_.setZero();
  delta_v_.setZero();
  delta_q_.setIdentity();
  jacobian_.setIdentity();
  covariance_.setZero();
}

void ImuPreintegration::push(double dt, const Eigen::Vector3d& acc, const Eigen::Vector3d& gyr,
                             double bridged_gap) {
  if (!std::isfinite(dt) || dt < 0.0) {
    throw std::invalid_argument("ImuPreintegration::push: dt must be finite and >= 0, got " +
                                std::to_string(dt));
  }
  requireFinite(acc, "accelerometer sample");
  requireFinite(gyr, "gyroscope sample");
  if (!std::isfinite(bridged_gap) || bridged_gap < 0.0) {
    throw std::invalid_argument("ImuPreintegration::push: bridged_gap must be finite and >= 0");
  }
  samples_.push_back(Sample{dt, acc, gyr, bridged_gap});
  integrateStep(dt, acc, gyr, bridged_gap);
}

void ImuPreintegration::repropagate(const Eigen::Vector3d& linearized_ba,
                                    const Eigen::Vector3d& linearized_bg) {
  requireFinite(linearized_ba, "accelerometer bias");
  requireFinite(linearized_bg, "gyroscope bias");
  linearized_ba_ = linearized_ba;
  linearized_bg_ = linearized_bg;
  reset();
  for (const Sample& s : samples_) integrateStep(s.dt, s.acc, s.gyr, s.bridged_gap);
}

void ImuPreintegration::integrateStep(double dt, const Eigen::Vector3d& acc_1,
                                      const Eigen::Vector3d& gyr_1, double bridged_gap) {
  using Eigen::Matrix3d;
  using Eigen::Vector3d;
  if (dt > 0.0) {
    // Nominal mid-point step (notes eqs. 70-72): average rate for the rotation, average of the
    // two endpoint specific forces (each rotated by its own attitude) for velocity and position.
    const Vector3d omega_dt = (0.5 * (gyr_0_ + gyr_1) - linearized_bg_) * dt;
    const Eigen::Quaterniond step_q = expQuaternion(omega_dt);
    const Eigen::Quaterniond q_1 = (delta_q_ * step_q).normalized();
    const Matrix3d R0 = delta_q_.toRotationMatrix();
    const Matrix3d R1 = q_1.toRotationMatrix();
    const Vector3d a0 = acc_0_ - linearized_ba_;
    const Vector3d a1 = acc_1 - linearized_ba_;
    const Vector3d mean_force = 0.5 * (R0 * a0 + R1 * a1);

    // Linearization of the same step. dtheta_1 = step_R^T dtheta_0 - Jr dt (dbg + noise);
    // the mean force depends on dtheta_0 directly (R0) and through dtheta_1 (R1).
    const Matrix3d step_rot_T = step_q.toRotationMatrix().transpose();
    const Matrix3d Jr_dt = rightJacobianSO3(omega_dt) * dt;
    const Matrix3d A0 = -R0 * skewSymmetric(a0);  // d(R0 a0)/d dtheta_0
    const Matrix3d A1 = -R1 * skewSymmetric(a1);  // d(R1 a1)/d dtheta_1
    const Matrix3d force_theta = 0.5 * (A0 + A1 * step_rot_T);
    const Matrix3d force_ba = -0.5 * (R0 + R1);
    const Matrix3d force_bg = -0.5 * A1 * Jr_dt;
    const Matrix3d force_gyr_noise = -0.25 * A1 * Jr_dt;  // each endpoint's gyro noise
    const double half_dt2 = 0.5 * dt * dt;

    Matrix15d F = Matrix15d::Identity();
    F.block<3, 3>(kOffsetP, kOffsetR) = half_dt2 * force_theta;
    F.block<3, 3>(kOffsetP, kOffsetV) = dt * Matrix3d::Identity();
    F.block<3, 3>(kOffsetP, kOffsetBa) = half_dt2 * force_ba;
    F.block<3, 3>(kOffsetP, kOffsetBg) = half_dt2 * force_bg;
    F.block<3, 3>(kOffsetR, kOffsetR) = step_rot_T;
    F.block<3, 3>(kOffsetR, kOffsetBg) = -Jr_dt;
    F.block<3, 3>(kOffsetV, kOffsetR) = dt * force_theta;
    F.block<3, 3>(kOffsetV, kOffsetBa) = dt * force_ba;
    F.block<3, 3>(kOffsetV, kOffsetBg) = dt * force_bg;

    // Noise order [n_a0, n_g0, n_a1, n_g1, n_ba, n_bg] (notes eq. 108).
    Eigen::Matrix<double, kImuStateSize, 18> V = Eigen::Matrix<double, kImuStateSize, 18>::Zero();
    V.block<3, 3>(kOffsetP, 0) = -half_dt2 * 0.5 * R0;
    V.block<3, 3>(kOffsetP, 3) = half_dt2 * force_gyr_noise;
    V.block<3, 3>(kOffsetP, 6) = -half_dt2 * 0.5 * R1;
    V.block<3, 3>(kOffsetP, 9) = half_dt2 * force_gyr_noise;
    V.block<3, 3>(kOffsetR, 3) = -0.5 * Jr_dt;
    V.block<3, 3>(kOffsetR, 9) = -0.5 * Jr_dt;
    V.block<3, 3>(kOffsetV, 0) = -dt * 0.5 * R0;
    V.block<3, 3>(kOffsetV, 3) = dt * force_gyr_noise;
    V.block<3, 3>(kOffsetV, 6) = -dt * 0.5 * R1;
    V.block<3, 3>(kOffsetV, 9) = dt * force_gyr_noise;
    V.block<3, 3>(kOffsetBa, 12) = dt * Matrix3d::Identity();
    V.block<3, 3>(kOffsetBg, 15) = dt * Matrix3d::Identity();

    jacobian_ = F * jacobian_;
    covariance_ = F * covariance_ * F.transpose() +
                  V * noise_variances_.asDiagonal() * V.transpose();
    if (bridged_gap > 0.0) {
      // The step's share of the gap's error, isotropic (so in any frame). Position and velocity
      // errors correlate as those of a white acceleration error (rho = sqrt(3) / 2), which also
      // keeps a one-step interval's covariance positive definite.
      const BridgedGapError gap = bridgedGapError(bridged_gap);
      const double share = std::min(1.0, dt / bridged_gap);
      const double var_p = share * gap.position * gap.position;
      const double var_v = share * gap.velocity * gap.velocity;
      const double cov_pv = 0.5 * std::sqrt(3.0 * var_p * var_v);
      const Matrix3d I = Matrix3d::Identity();
      covariance_.block<3, 3>(kOffsetP, kOffsetP) += var_p * I;
      covariance_.block<3, 3>(kOffsetV, kOffsetV) += var_v * I;
      covariance_.block<3, 3>(kOffsetP, kOffsetV) += cov_pv * I;
      covariance_.block<3, 3>(kOffsetV, kOffsetP) += cov_pv * I;
      covariance_.block<3, 3>(kOffsetR, kOffsetR) +=
          share * gap.rotation * gap.rotation * I;
    }

    delta_p_ += delta_v_ * dt + half_dt2 * mean_force;
    delta_v_ += dt * mean_force;
    delta_q_ = q_1;
    sum_dt_ += dt;
  }
  acc_0_ = acc_1;
  gyr_0_ = gyr_1;
}

ImuPreintegration::CorrectedDelta ImuPreintegration::correctedDelta(
    const Eigen::Vector3d& ba, const Eigen::Vector3d& bg) const {
  const Eigen::Vector3d dba = ba - linearized_ba_;
  const Eigen::Vector3d dbg = bg - linearized_bg_;
  CorrectedDelta c;
  c.p = delta_p_ + dpDba() * dba + dpDbg() * dbg;
  c.v = delta_v_ + dvDba() * dba + dvDbg() * dbg;
  c.q = (delta_q_ * expQuaternion(dqDbg() * dbg)).normalized();
  return c;
}

ImuPreintegration::Vector15d ImuPreintegration::evaluate(
    const Eigen::Vector3d& Pi, const Eigen::Quaterniond& Qi, const Eigen::Vector3d& Vi,
    const Eigen::Vector3d& Bai, const Eigen::Vector3d& Bgi, const Eigen::Vector3d& Pj,
    const Eigen::Quaterniond& Qj, const Eigen::Vector3d& Vj, const Eigen::Vector3d& Baj,
    const Eigen::Vector3d& Bgj) const {
  const CorrectedDelta c = correctedDelta(Bai, Bgi);
  const Eigen::Quaterniond Qi_inv = Qi.conjugate();
  const double T = sum_dt_;
  Eigen::Quaterniond error_q = c.q.conjugate() * Qi_inv * Qj;
  if (error_q.w() < 0.0) error_q.coeffs() = -error_q.coeffs();
  Vector15d r;
  r.segment<3>(kOffsetP) = Qi_inv * (Pj - Pi - Vi * T + 0.5 * gravity_ * T * T) - c.p;
  r.segment<3>(kOffsetR) = 2.0 * error_q.vec();
  r.segment<3>(kOffsetV) = Qi_inv * (Vj - Vi + gravity_ * T) - c.v;
  r.segment<3>(kOffsetBa) = Baj - Bai;
  r.segment<3>(kOffsetBg) = Bgj - Bgi;
  return r;
}

}  // namespace vins_estimator
