// Visual-inertial alignment (paper V-B, notes 4.3): matches the up-to-scale vision-only SfM with
// the IMU preintegration of consecutive frames to get the gyroscope bias, the frame velocities,
// the gravity vector in the SfM frame c0 and the metric scale. The accelerometer bias is not
// estimated (it is hardly separable from gravity over a short window; it stays at the
// preintegrations' linearization value).
//
//  1. Gyroscope bias: Gauss-Newton on sum_k |2 vec(gamma_k(bg)^-1 (x) R_{b_k b_{k+1}})|^2 with the
//     first-order correction gamma_k(bg) = gamma_k (x) Exp(J_k (bg - bg_lin,k)), J_k = dqDbg(),
//     then every preintegration is repropagated with the new bias.
//  2. Linear alignment, unknowns X = [v_0^{b_0} .. v_n^{b_n}, g^{c0}, s] (velocities in their own
//     body frame), per interval k -> k+1 of length dt (paper eqs. 9-11, notes eq. 142):
//       -v_k dt + R_k^T g dt^2/2 + R_k^T (p_{k+1} - p_k) s = alpha + R_k^T R_{k+1} t_bc - t_bc
//       -v_k + R_k^T R_{k+1} v_{k+1} + R_k^T g dt          = beta
//     with R_k = R_{c0 b_k} and p_k the up-to-scale camera positions, solved by column-equilibrated
//     pivoted QR of the stacked system.
//  3. Gravity refinement: g = g_norm * g_hat + [b1 b2] w on the tangent plane of the current
//     direction, the same system solved for (v, w, s), iterated; |g| = g_norm throughout.
// Refused (success = false, reason) when: too few frames, a rank-deficient system, a linear
// |g| farther than max_gravity_norm_error from g_norm, a non-positive scale, or a scale whose
// relative standard deviation (from the residual) exceeds max_scale_relative_std (too little
// acceleration to observe it). The estimator must then retry with a later window.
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

struct AlignmentOptions {
  double g_norm = 9.81;
  double max_gravity_norm_error = 1.0;  // m/s^2, linear solution before refinement
  int gyro_bias_iterations = 2;         // Gauss-Newton passes, each followed by repropagation
  int gravity_refinement_iterations = 4;
  // Simulated windows: ~0.004 with hand-held excitation, ~0.012 with a third of it, 0.12-0.22
  // at constant velocity (where the scale comes out 30-60 % wrong).
  double max_scale_relative_std = 0.05;

  void validate() const;  // throws std::invalid_argument naming the bad field
};

struct AlignmentResult {
  bool success = false;
  std::string reason;
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();  // now every preintegration's linearized bg
  std::vector<Eigen::Vector3d> velocities_body;         // v_{b_k}^{b_k}, per frame
  Eigen::Vector3d gravity_c0 = Eigen::Vector3d::Zero(); // refined, |g| = g_norm
  double scale = 0.0;                                   // metric = scale * SfM units
  double linear_gravity_norm = 0.0;                     // |g| of step 2
  double linear_scale = 0.0;                            // s of step 2
  double scale_relative_std = 0.0;                      // of the final solve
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
