// Completing the initialization (paper V-B.4): the rotation from the SfM frame c0 to the
// gravity-aligned world frame, and the window's poses, velocities and depths moved into it.
// World convention: z up, gravity g^w = (0, 0, g_norm) (paper sign); the world's yaw is fixed by
// the first window frame (its body yaw is 0) and its origin is the first body position.
#pragma once

#include "vins_estimator/initial/visual_inertial_alignment.h"

#include <Eigen/Core>
#include <vector>

namespace vins_estimator {

class FeatureManager;

// Yaw of R in the z-y-x (yaw-pitch-roll) convention: atan2(R(1,0), R(0,0)), the heading of the
// body x axis. Ill-conditioned near pitch +-90 deg (body x vertical, as the EuRoC IMU): the
// world's yaw is then arbitrary, which is still a valid gauge (yaw is unobservable).
double yawOf(const Eigen::Matrix3d& R);

// R_{w c0} with R_{w c0} gravity_c0 = |gravity_c0| e_z and yawOf(R_{w c0} R_c0_b0) = 0.
// Throws std::invalid_argument for a zero or non-finite gravity.
Eigen::Matrix3d gravityAlignedRotation(const Eigen::Vector3d& gravity_c0,
                                       const Eigen::Matrix3d& R_c0_b0);

struct WorldWindow {
  Eigen::Matrix3d R_w_c0 = Eigen::Matrix3d::Identity();
  Eigen::Vector3d gravity_w = Eigen::Vector3d::Zero();  // R_w_c0 * gravity_c0 = (0, 0, g)
  std::vector<Eigen::Matrix3d> R_wb;  // per frame
  std::vector<Eigen::Vector3d> p_wb;  // metric, p_wb[0] = 0
  std::vector<Eigen::Vector3d> v_wb;
};

// Metric body positions s p_{c_k} - R_{c0 b_k} t_bc (paper eq. 6) relative to frame 0, rotated
// with R_w_c0; velocities R_w_c0 R_{c0 b_k} v_{b_k}^{b_k}. When `features` is given its depths,
// triangulated in the up-to-scale SfM frame, are multiplied by the scale (a depth does not change
// with the rotation). Throws std::invalid_argument when the alignment did not succeed or its
// velocities do not match the frames.
WorldWindow alignWindowToWorld(const std::vector<AlignmentFrame>& frames,
                               const AlignmentResult& alignment, const Eigen::Vector3d& t_bc,
                               FeatureManager* features = nullptr);

}  // namespace vins_estimator
