// IMU preintegration between two frames (paper IV-B and Appendix A; notes section 2):
// mid-point integration of alpha (dp), beta (dv), gamma (dq) in the frame of the first IMU sample,
// with the 15x15 error-state Jacobian J (w.r.t. the error state at the first sample, so its bias
// columns give the first-order bias correction) and covariance P.
//
// Error state order [dp, dtheta, dv, dba, dbg] (state_layout.h), dtheta right-multiplied:
// gamma = gamma_hat (x) Exp(dtheta). The step Jacobian F and noise Jacobian V have the structure of
// the notes' eqs. (94)-(108) but are the exact linearization of the discrete mid-point step: the
// rotation blocks use Exp(-w dt) and the right Jacobian Jr(w dt) where the notes write the
// first-order I - [w]x dt and I. Hence J's bias blocks are the exact derivatives of the
// integrated deltas (checked against repropagation in the tests).
#pragma once

#include "vins_estimator/imu_noise.h"
#include "vins_estimator/state_layout.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace vins_estimator {

// How wrong a bridged IMU gap is: per-axis standard deviations of the error of integrating the
// linear interpolation of a gap's two end samples instead of the samples it lost, for a gap of
// `gap` s. Twice the RMS error measured by cutting gaps of 0.1-5 s into the real EuRoC V1_01
// IMU stream (a flying MAV; docs/benchmarks.md, "Faults"): the rotation error grows about
// linearly, velocity and position faster, as the attitude error tilts gravity.
struct BridgedGapError {
  double rotation;  // rad
  double velocity;  // m/s
  double position;  // m
};
// Gaps longer than this (s) take its error: at 1 rad of rotation error the IMU factor's
// small-angle model no longer describes the interval, which then carries practically no
// information and the window's visual constraints alone carry the motion.
constexpr double kBridgedGapModelLimit = 5.0;
BridgedGapError bridgedGapError(double gap);

class ImuPreintegration {
 public:
  using Matrix15d = Eigen::Matrix<double, kImuStateSize, kImuStateSize>;
  using Vector15d = Eigen::Matrix<double, kImuStateSize, 1>;

  struct Sample {
    double dt;            // time since the previous sample (s)
    Eigen::Vector3d acc;  // accelerometer (m/s^2), specific force: reads +g up at rest
    Eigen::Vector3d gyr;  // gyroscope (rad/s)
    double bridged_gap = 0.0;  // > 0: the step bridges an IMU gap this long (ImuSample)
  };

  // Deltas after the first-order bias correction of eqs. (114)-(116).
  struct CorrectedDelta {
    Eigen::Vector3d p;
    Eigen::Quaterniond q;
    Eigen::Vector3d v;
  };

  // Starts at the first sample (acc_0, gyr_0) with the linearization biases. `gravity` is g^w of
  // the residual (paper convention: (0, 0, g_norm), i.e. pointing up). Throws
  // std::invalid_argument on non-finite input or invalid noise.
  ImuPreintegration(const Eigen::Vector3d& acc_0, const Eigen::Vector3d& gyr_0,
                    const Eigen::Vector3d& linearized_ba, const Eigen::Vector3d& linearized_bg,
                    const ImuNoise& noise, const Eigen::Vector3d& gravity);

  // Integrates one more sample, `dt` seconds after the previous one. dt = 0 is accepted (duplicate
  // stamps: nothing is integrated); negative or non-finite input throws std::invalid_argument.
  // `bridged_gap` > 0: the step interpolates across an IMU gap of that length; the gap's error
  // (bridgedGapError), in proportion dt / bridged_gap, is added to the covariance.
  void push(double dt, const Eigen::Vector3d& acc, const Eigen::Vector3d& gyr,
            double bridged_gap = 0.0);

  // Integrates the whole buffer again with new linearization biases (when the bias estimate has
  // moved too far for the first-order correction; the caller decides when).
  void repropagate(const Eigen::Vector3d& linearized_ba, const Eigen::Vector3d& linearized_bg);

  CorrectedDelta correctedDelta(const Eigen::Vector3d& ba, const Eigen::Vector3d& bg) const;

  // Residual of eq. (158) (unweighted), order [P, R, V, BA, BG]:
  //   r_p = Qi^-1 (Pj - Pi - Vi T + g T^2 / 2) - alpha_corr
  //   r_q = 2 vec(gamma_corr^-1 (x) Qi^-1 (x) Qj)   (sign chosen so the real part is >= 0)
  //   r_v = Qi^-1 (Vj - Vi + g T) - beta_corr
  //   r_ba = Baj - Bai,  r_bg = Bgj - Bgi
  // with the deltas corrected to (Bai, Bgi).
  Vector15d evaluate(const Eigen::Vector3d& Pi, const Eigen::Quaterniond& Qi,
                     const Eigen::Vector3d& Vi, const Eigen::Vector3d& Bai,
                     const Eigen::Vector3d& Bgi, const Eigen::Vector3d& Pj,
                     const Eigen::Quaterniond& Qj, const Eigen::Vector3d& Vj,
                     const Eigen::Vector3d& Baj, const Eigen::Vector3d& Bgj) const;

  double sumDt() const { return sum_dt_; }
  const Eigen::Vector3d& deltaP() const { return delta_p_; }
  const Eigen::Quaterniond& deltaQ() const { return delta_q_; }
  const Eigen::Vector3d& deltaV() const { return delta_v_; }
  const Matrix15d& jacobian() const { return jacobian_; }
  const Matrix15d& covariance() const { return covariance_; }
  const Eigen::Vector3d& linearizedBa() const { return linearized_ba_; }
  const Eigen::Vector3d& linearizedBg() const { return linearized_bg_; }
  const Eigen::Vector3d& gravity() const { return gravity_; }
  const ImuNoise& noise() const { return noise_; }
  const Eigen::Vector3d& firstAcc() const { return first_acc_; }
  const Eigen::Vector3d& firstGyr() const { return first_gyr_; }
  const Eigen::Vector3d& lastAcc() const { return acc_0_; }
  const Eigen::Vector3d& lastGyr() const { return gyr_0_; }
  const std::vector<Sample>& samples() const { return samples_; }

  // Bias Jacobian blocks of J (eqs. 178-179).
  Eigen::Matrix3d dpDba() const { return jacobian_.block<3, 3>(kOffsetP, kOffsetBa); }
  Eigen::Matrix3d dpDbg() const { return jacobian_.block<3, 3>(kOffsetP, kOffsetBg); }
  Eigen::Matrix3d dqDbg() const { return jacobian_.block<3, 3>(kOffsetR, kOffsetBg); }
  Eigen::Matrix3d dvDba() const { return jacobian_.block<3, 3>(kOffsetV, kOffsetBa); }
  Eigen::Matrix3d dvDbg() const { return jacobian_.block<3, 3>(kOffsetV, kOffsetBg); }

 private:
  void reset();
  void integrateStep(double dt, const Eigen::Vector3d& acc_1, const Eigen::Vector3d& gyr_1,
                     double bridged_gap);

  ImuNoise noise_;
  Eigen::Vector3d gravity_;
  Eigen::Matrix<double, 18, 1> noise_variances_;  // diag of Q, eq. (111)
  Eigen::Vector3d first_acc_, first_gyr_;
  Eigen::Vector3d linearized_ba_, linearized_bg_;
  std::vector<Sample> samples_;

  // Running state.
  Eigen::Vector3d acc_0_, gyr_0_;  // previous sample (left end of the next step)
  double sum_dt_ = 0.0;
  Eigen::Vector3d delta_p_, delta_v_;
  Eigen::Quaterniond delta_q_;
  Matrix15d jacobian_, covariance_;
};

}  // namespace vins_estimator
