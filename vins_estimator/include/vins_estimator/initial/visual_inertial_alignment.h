// Visual-inertial alignment (paper V-B, notes 4.3): matches the up-to-scale vision-only SfM with
// the IMU preintegration of consecutive frames to get the gyroscope bias, the frame velocities,
// the gravity vector in the SfM frame c0, the metric scale and the accelerometer bias (hardly
// separable from gravity over a short window: estimated with a prior that keeps it near zero
// unless the window's rotation tells them apart).
//
//  1. Gyroscope bias: Gauss-Newton on sum_k |2 vec(gamma_k(bg)^-1 (x) R_{b_k b_{k+1}})|^2 with the
//     first-order correction gamma_k(bg) = gamma_k (x) Exp(J_k (bg - bg_lin,k)), J_k = dqDbg(),
//     then every preintegration is repropagated with the new bias.
//  2. Linear alignment, unknowns X = [v_0^{b_0} .. v_n^{b_n}, g^{c0}, s, dba] (velocities in their own
//     body frame), per interval k -> k+1 of length dt (paper eqs. 9-11, notes eq. 142):
//       -v_k dt + R_k^T g dt^2/2 + R_k^T (p_{k+1} - p_k) s - J_p dba = alpha + R_k^T R_{k+1} t_bc - t_bc
//       -v_k + R_k^T R_{k+1} v_{k+1} + R_k^T g dt          - J_v dba = beta
//     with R_k = R_{c0 b_k} and p_k the up-to-scale camera positions, solved by column-equilibrated
//     pivoted QR of the stacked system.
//  3. Gravity refinement: g = g_norm * g_hat + [b1 b2] w on the tangent plane of the current
//     direction, the same system solved for (v, w, s), iterated; |g| = g_norm throughout.
// Refused (success = false, reason) when: too few frames, a rank-deficient system, a linear
// |g| farther than max_gravity_norm_error from g_norm, a non-positive scale, a scale whose
// relative standard deviation (from the residual) exceeds max_scale_relative_std (too little
// acceleration to observe it), or a whitened residual above max_residual_rms (vision and IMU
// disagree). The estimator must then retry with a later window.
// The equations of each interval are whitened by their covariance (preintegration, the
// vision-only pose errors, AlignmentNoise), and the accelerometer bias is estimated with a zero-mean
// prior (AlignmentNoise::accel_bias): a long interval (the sensor resting before it moves) then
// weighs what it knows instead of dominating the fit.
#pragma once

#include "vins_estimator/imu_preintegration.h"

#include <Eigen/Core>
#include <string>
#include <vector>

namespace vins_estimator {

struct AlignmentFrame {
  // Body orientation in the SfM frame: R_{c0 b_k} = R_{c0 c_k} R_bc^T.
  Eigen::Matrix3d R_c0_b = Eigen::Matrix3d::Identity();
  // Camera position in the SfM frame, up to scale (p-bar_{c_k}^{c0}).
  Eigen::Vector3d p_c0_c = Eigen::Vector3d::Zero();
  // Preintegration from the previous frame to this one (ignored for frames[0]); repropagated in
  // place by the gyroscope bias step. Not owned.
  ImuPreintegration* preintegration = nullptr;
};

// Standard deviations that weight the alignment's equations, interval by interval (with the
// preintegration's own covariance). Only their ratios matter: the scale's uncertainty is
// scaled by the residual.
struct AlignmentNoise {
  double accel_bias = 0.1;  // m/s^2: prior of the accelerometer bias (zero mean)
  double position = 0.01;   // m: vision-only camera position error, per frame pair
  double rotation = 0.002;  // rad: vision-only rotation error (tilts gravity by as much)
};

struct AlignmentOptions {
  double g_norm = 9.81;
  double max_gravity_norm_error = 1.0;  // m/s^2, linear solution before refinement
  int gyro_bias_iterations = 2;         // Gauss-Newton passes, each followed by repropagation
  int gravity_refinement_iterations = 4;
  // Simulated windows: ~0.004 with hand-held excitation, ~0.012 with a third of it, 0.12-0.22
  // at constant velocity (where the scale comes out 30-60 % wrong).
  double max_scale_relative_std = 0.05;
  // The whitened residual RMS is ~0.1 on simulated windows (AlignmentNoise is pessimistic);
  // above 1 the window does not fit even that noise model (a camera-IMU time or rotation offset,
  // a wrong feature track): ~1.4 with a 20 deg extrinsic rotation error, ~3 with the IMU 100 ms off.
  double max_residual_rms = 1.0;
  AlignmentNoise noise;

  void validate() const;  // throws std::invalid_argument naming the bad field
};

struct AlignmentResult {
  bool success = false;
  std::string reason;
  bool scale_unobservable = false;  // refused only by max_scale_relative_std
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();  // now every preintegration's linearized bg
  std::vector<Eigen::Vector3d> velocities_body;         // v_{b_k}^{b_k}, per frame
  Eigen::Vector3d gravity_c0 = Eigen::Vector3d::Zero(); // refined, |g| = g_norm
  double scale = 0.0;                                   // metric = scale * SfM units
  // Estimated with a zero-mean prior (AlignmentNoise::accel_bias); the preintegrations are still
  // linearized at their previous value.
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();
  double linear_gravity_norm = 0.0;                     // |g| of step 2
  double linear_scale = 0.0;                            // s of step 2
  double scale_relative_std = 0.0;                      // of the final solve
  double residual_rms = 0.0;     // of the final solve, whitened (~1: fits AlignmentNoise)
  double gravity_std_deg = 0.0;  // of the final solve's gravity direction, worst axis
};

// Step 1 alone. Returns the bias and repropagates the preintegrations with it; throws
// std::invalid_argument when a frame after the first has no preintegration.
Eigen::Vector3d solveGyroscopeBias(std::vector<AlignmentFrame>& frames, int iterations = 2);

// Steps 1-3. `t_bc` is the camera position in the body frame. Throws std::invalid_argument on a
// missing preintegration or non-finite frame data; refusals are reported in the result.
AlignmentResult alignVisualInertial(std::vector<AlignmentFrame>& frames,
                                    const Eigen::Vector3d& t_bc,
                                    const AlignmentOptions& options = AlignmentOptions());

}  // namespace vins_estimator
