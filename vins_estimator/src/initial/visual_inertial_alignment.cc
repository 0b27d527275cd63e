#include "vins_estimator/initial/visual_inertial_alignment.h"

#include "vins_estimator/state_layout.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/QR>
#include <cmath>
#include <stdexcept>

namespace vins_estimator {

namespace {

void requireFrames(const std::vector<AlignmentFrame>& frames) {
  for (size_t k = 0; k < frames.size(); ++k) {
    const AlignmentFrame& f = frames[k];
    if (!f.R_c0_b.allFinite() || !f.p_c0_c.allFinite()) {
      throw std::invalid_argument("visual-inertial alignment: frame " + std::to_string(k) +
                                  " has a non-finite pose");
    }
    if (k > 0 && f.preintegration == nullptr) {
      throw std::invalid_argument("visual-inertial alignment: frame " + std::to_string(k) +
                                  " has no preintegration from frame " + std::to_string(k - 1));
    }
  }
}

// Two orthonormal vectors spanning the plane orthogonal to `direction` (columns).
Eigen::Matrix<double, 3, 2> tangentBasis(const Eigen::Vector3d& direction) {
  const Eigen::Vector3d a = direction.normalized();
  // Helper axis: the one least aligned with the direction, so the cross product is well-defined.
  Eigen::Vector3d helper = Eigen::Vector3d::Zero();
  Eigen::Index axis = 0;
  a.cwiseAbs().minCoeff(&axis);
  helper(axis) = 1.0;
  Eigen::Matrix<double, 3, 2> basis;
  basis.col(0) = a.cross(helper).normalized();
  basis.col(1) = a.cross(basis.col(0));
  return basis;
}

struct LinearSolution {
  bool ok = false;
  std::string reason;
  Eigen::VectorXd x;  // [v_0 .. v_{n-1}, gravity parameters, s]
  double scale_relative_std = 0.0;
  double residual_rms = 0.0;      // whitened: ~1 when the window fits the noise model
  double gravity_std_deg = 0.0;   // direction, along its least certain axis
};

// Covariance of one interval's equations [position rows; velocity rows]: the preintegration's
// own (white noise and bias random walk) and the vision-only poses' errors (a metric position
// error, and a rotation error that tilts gravity over the interval).
Eigen::Matrix<double, 6, 6> intervalCovariance(const ImuPreintegration& pre,
                                               const AlignmentNoise& noise, double g_norm) {
  const double dt = pre.sumDt();
  Eigen::Matrix<double, 6, 6> cov;
  const ImuPreintegration::Matrix15d& P = pre.covariance();
  cov.block<3, 3>(0, 0) = P.block<3, 3>(kOffsetP, kOffsetP);
  cov.block<3, 3>(0, 3) = P.block<3, 3>(kOffsetP, kOffsetV);
  cov.block<3, 3>(3, 0) = P.block<3, 3>(kOffsetV, kOffsetP);
  cov.block<3, 3>(3, 3) = P.block<3, 3>(kOffsetV, kOffsetV);
  const double g_tilt = noise.rotation * g_norm;
  const double position = noise.position * noise.position + std::pow(0.5 * g_tilt * dt * dt, 2);
  cov.block<3, 3>(0, 0).diagonal().array() += position;
  cov.block<3, 3>(3, 3).diagonal().array() += std::pow(g_tilt * dt, 2);
  return cov;
}

// Stacks eqs. (9)-(11) with g = gravity_offset + gravity_basis * w and the accelerometer bias
// correction dba (first order, through the preintegration's Jacobians, with a zero-mean prior of
// noise.accel_bias) and solves for [v, w, s, dba].
LinearSolution solveAlignmentSystem(const std::vector<AlignmentFrame>& frames,
                                    const Eigen::Vector3d& t_bc,
                                    const Eigen::MatrixXd& gravity_basis,
                                    const Eigen::Vector3d& gravity_offset,
                                    const AlignmentNoise& noise, double gravity_norm) {
  LinearSolution solution;
  const int n = static_cast<int>(frames.size());
  const int gravity_dims = static_cast<int>(gravity_basis.cols());
  const int cols = 3 * n + gravity_dims + 4;
  const int rows = 6 * (n - 1) + 3;
  const int g_col = 3 * n;
  const int s_col = g_col + gravity_dims;
  const int ba_col = s_col + 1;
  if (rows <= cols) {
    solution.reason = std::to_string(n) + " frames give " + std::to_string(rows) +
                      " equations for " + std::to_string(cols) + " unknowns";
    return solution;
  }

  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(rows, cols);
  Eigen::VectorXd z(rows);
  for (int j = 1; j < n; ++j) {
    const int i = j - 1;
    const ImuPreintegration& pre = *frames[j].preintegration;
    const double dt = pre.sumDt();
    const Eigen::Matrix3d Ri_T = frames[i].R_c0_b.transpose();
    const Eigen::Matrix3d Ri_T_Rj = Ri_T * frames[j].R_c0_b;
    const int r = 6 * i;
    H.block<3, 3>(r, 3 * i) = -dt * Eigen::Matrix3d::Identity();
    H.block(r, g_col, 3, gravity_dims) = 0.5 * dt * dt * Ri_T * gravity_basis;
    H.block<3, 1>(r, s_col) = Ri_T * (frames[j].p_c0_c - frames[i].p_c0_c);
    z.segment<3>(r) =
        pre.deltaP() + Ri_T_Rj * t_bc - t_bc - 0.5 * dt * dt * Ri_T * gravity_offset;
    H.block<3, 3>(r + 3, 3 * i) = -Eigen::Matrix3d::Identity();
    H.block<3, 3>(r + 3, 3 * j) = Ri_T_Rj;
    H.block(r + 3, g_col, 3, gravity_dims) = dt * Ri_T * gravity_basis;
    z.segment<3>(r + 3) = pre.deltaV() - dt * Ri_T * gravity_offset;
    H.block<3, 3>(r, ba_col) = -pre.dpDba();
    H.block<3, 3>(r + 3, ba_col) = -pre.dvDba();

    // Whiten the interval's six rows (see intervalCovariance): intervals of very different
    // lengths (a long one while the sensor rested before initialization) then count by what
    // they know, and the residual measures the fit instead of the longest interval's bias drift.
    const Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt(intervalCovariance(pre, noise, gravity_norm));
    if (llt.info() == Eigen::Success) {
      const Eigen::Matrix<double, 6, 6> L = llt.matrixL();
      H.middleRows<6>(r) = L.triangularView<Eigen::Lower>().solve(H.middleRows<6>(r));
      z.segment<6>(r) = L.triangularView<Eigen::Lower>().solve(z.segment<6>(r));
    }
  }
  // The bias prior: over a short window the bias is hardly separable from gravity, and the prior
  // keeps it at zero then.
  H.block<3, 3>(rows - 3, ba_col) = Eigen::Matrix3d::Identity() / noise.accel_bias;
  z.tail<3>().setZero();

  // Column equilibration: velocities, gravity and scale have very different magnitudes.
  Eigen::VectorXd column_scale(cols);
  for (int c = 0; c < cols; ++c) {
    const double norm = H.col(c).norm();
    column_scale(c) = norm > 0.0 ? 1.0 / norm : 1.0;
  }
  const Eigen::MatrixXd Hs = H * column_scale.asDiagonal();
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(Hs);
  qr.setThreshold(1e-9);
  if (qr.rank() < cols) {
    solution.reason = "degenerate motion: alignment system has rank " +
                      std::to_string(qr.rank()) + " < " + std::to_string(cols);
    return solution;
  }
  const Eigen::VectorXd y = qr.solve(z);
  solution.x = column_scale.asDiagonal() * y;
  if (!solution.x.allFinite()) {
    solution.reason = "alignment system gave a non-finite solution";
    return solution;
  }
  // Scale uncertainty from the residual: cov(x) = sigma^2 (H^T H)^-1.
  const double sigma2 = (z - H * solution.x).squaredNorm() / (rows - cols);
  const Eigen::MatrixXd information = Hs.transpose() * Hs;
  const double s_variance =
      sigma2 * information.inverse()(s_col, s_col) * column_scale(s_col) * column_scale(s_col);
  solution.scale_relative_std = std::sqrt(std::max(0.0, s_variance)) / std::abs(solution.x(s_col));
  solution.residual_rms = std::sqrt(sigma2);
  // Gravity direction: the covariance of its parameters, across the direction (a free vector's
  // part along itself is its norm).
  const Eigen::MatrixXd covariance = sigma2 * column_scale.asDiagonal() * information.inverse() *
                                     column_scale.asDiagonal();
  Eigen::MatrixXd g_cov = covariance.block(g_col, g_col, gravity_dims, gravity_dims);
  if (gravity_dims == 3) {
    const Eigen::Vector3d g_hat = solution.x.segment<3>(g_col).normalized();
    const Eigen::Matrix3d across = Eigen::Matrix3d::Identity() - g_hat * g_hat.transpose();
    g_cov = across * g_cov * across;
  }
  const double g_direction = (gravity_offset + gravity_basis * solution.x.segment(g_col, gravity_dims)).norm();
  solution.gravity_std_deg = std::sqrt(std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(g_cov).eigenvalues().maxCoeff())) /
                             std::max(g_direction, 1e-9) * 180.0 / M_PI;
  solution.ok = true;
  return solution;
}

}  // namespace

void AlignmentOptions::validate() const {
  auto require = [](bool ok, const std::string& message) {
    if (!ok) throw std::invalid_argument("AlignmentOptions: " + message);
  };
  require(std::isfinite(g_norm) && g_norm > 0.0, "g_norm must be finite and > 0");
  require(std::isfinite(max_gravity_norm_error) && max_gravity_norm_error > 0.0,
          "max_gravity_norm_error must be finite and > 0");
  require(gyro_bias_iterations >= 1, "gyro_bias_iterations must be >= 1");
  require(gravity_refinement_iterations >= 1, "gravity_refinement_iterations must be >= 1");
  require(std::isfinite(max_scale_relative_std) && max_scale_relative_std > 0.0,
          "max_scale_relative_std must be finite and > 0");
  require(std::isfinite(max_residual_rms) && max_residual_rms > 0.0,
          "max_residual_rms must be finite and > 0");
  require(std::isfinite(noise.accel_bias) && noise.accel_bias > 0.0,
          "noise.accel_bias must be finite and > 0");
  require(std::isfinite(noise.position) && noise.position > 0.0,
          "noise.position must be finite and > 0");
  require(std::isfinite(noise.rotation) && noise.rotation >= 0.0,
          "noise.rotation must be finite and >= 0");
}

Eigen::Vector3d solveGyroscopeBias(std::vector<AlignmentFrame>& frames, int iterations) {
  requireFrames(frames);
  if (frames.size() < 2) {
    throw std::invalid_argument("solveGyroscopeBias: need at least 2 frames");
  }
  Eigen::Vector3d bias = frames[1].preintegration->linearizedBg();
  for (int iteration = 0; iteration < iterations; ++iteration) {
    // Normal equations in the absolute bias: r_k ~ J_k (bg - bg_lin,k).
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (size_t k = 1; k < frames.size(); ++k) {
      const ImuPreintegration& pre = *frames[k].preintegration;
      const Eigen::Quaterniond visual(frames[k - 1].R_c0_b.transpose() * frames[k].R_c0_b);
      const Eigen::Matrix3d J = pre.dqDbg();
      const Eigen::Vector3d r = 2.0 * (pre.deltaQ().inverse() * visual).vec();
      A += J.transpose() * J;
      b += J.transpose() * (r + J * pre.linearizedBg());
    }
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(A);
    const Eigen::Vector3d solved = ldlt.solve(b);
    if (ldlt.info() != Eigen::Success || !solved.allFinite()) break;  // keep the last bias
    bias = solved;
    for (size_t k = 1; k < frames.size(); ++k) {
      frames[k].preintegration->repropagate(frames[k].preintegration->linearizedBa(), bias);
    }
  }
  return bias;
}

AlignmentResult alignVisualInertial(std::vector<AlignmentFrame>& frames,
                                    const Eigen::Vector3d& t_bc, const AlignmentOptions& options) {
  options.validate();
  requireFrames(frames);
  if (!t_bc.allFinite()) throw std::invalid_argument("alignVisualInertial: non-finite t_bc");
  AlignmentResult result;
  const int n = static_cast<int>(frames.size());
  if (n < 4) {
    result.reason = "need at least 4 frames, got " + std::to_string(n);
    return result;
  }

  result.gyro_bias = solveGyroscopeBias(frames, options.gyro_bias_iterations);

  // Linear alignment with a free gravity vector.
  const LinearSolution linear = solveAlignmentSystem(frames, t_bc, Eigen::Matrix3d::Identity(),
                                                     Eigen::Vector3d::Zero(), options.noise,
                                                     options.g_norm);
  if (!linear.ok) {
    result.reason = "linear alignment: " + linear.reason;
    return result;
  }
  const Eigen::Vector3d g_linear = linear.x.segment<3>(3 * n);
  result.linear_gravity_norm = g_linear.norm();
  result.linear_scale = linear.x(3 * n + 3);
  if (!(std::abs(result.linear_gravity_norm - options.g_norm) <= options.max_gravity_norm_error)) {
    result.reason = "linear alignment: |g| = " + std::to_string(result.linear_gravity_norm) +
                    " m/s^2, expected " + std::to_string(options.g_norm) + " +- " +
                    std::to_string(options.max_gravity_norm_error);
    return result;
  }
  if (!(result.linear_scale > 0.0)) {
    result.reason = "linear alignment: non-positive scale " + std::to_string(result.linear_scale);
    return result;
  }

  // Gravity refinement on the sphere |g| = g_norm.
  Eigen::Vector3d g = g_linear.normalized() * options.g_norm;
  LinearSolution refined;
  for (int iteration = 0; iteration < options.gravity_refinement_iterations; ++iteration) {
    const Eigen::Matrix<double, 3, 2> basis = tangentBasis(g);
    refined = solveAlignmentSystem(frames, t_bc, basis, g, options.noise, options.g_norm);
    if (!refined.ok) {
      result.reason = "gravity refinement: " + refined.reason;
      return result;
    }
    g = (g + basis * refined.x.segment<2>(3 * n)).normalized() * options.g_norm;
  }
  result.gravity_c0 = g;
  result.scale = refined.x(3 * n + 2);
  result.accel_bias = frames[1].preintegration->linearizedBa() + refined.x.segment<3>(3 * n + 3);
  result.scale_relative_std = refined.scale_relative_std;
  result.residual_rms = refined.residual_rms;
  result.gravity_std_deg = refined.gravity_std_deg;
  result.velocities_body.resize(n);
  for (int k = 0; k < n; ++k) result.velocities_body[k] = refined.x.segment<3>(3 * k);
  if (!(result.scale > 0.0)) {
    result.reason = "gravity refinement: non-positive scale " + std::to_string(result.scale);
    return result;
  }
  if (!(result.residual_rms <= options.max_residual_rms)) {
    result.reason = "vision and IMU disagree: whitened alignment residual RMS " +
                    std::to_string(result.residual_rms) + " > " +
                    std::to_string(options.max_residual_rms);
    return result;
  }
  if (!(result.scale_relative_std <= options.max_scale_relative_std)) {
    // The std is scaled by the residual: noisy vision (blur, dim light) needs more acceleration.
    result.scale_unobservable = true;
    result.reason = "scale poorly observable (too little acceleration for the window's noise): "
                    "relative std " + std::to_string(result.scale_relative_std) + " > " +
                    std::to_string(options.max_scale_relative_std) + " at a whitened residual RMS "
                    "of " + std::to_string(result.residual_rms);
    return result;
  }
  result.success = true;
  return result;
}

}  // namespace vins_estimator
