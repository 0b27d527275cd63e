// Test helper: a smooth analytic body trajectory with exact derivatives, and the noise-free IMU
// readings it produces (paper eq. 1 without noise: acc = R^T (a + g) + b_a, gyr = w + b_g).
#pragma once

#include "vins_estimator/so3.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace vins_estimator {
namespace testing_support {

struct MotionState {
  Eigen::Vector3d p, v, a;         // world position, velocity, acceleration
  Eigen::Quaterniond q;            // body -> world
  Eigen::Vector3d angular_rate;    // body frame
};

// p(t) = p0 + A sin(w t + phase); rotation vector phi(t) = phi0 + B sin(u t + phase_r),
// R = Exp(phi), body rate = Jr(phi) phi_dot (exact).
struct SmoothTrajectory {
  Eigen::Vector3d p0 = Eigen::Vector3d(1.0, -0.5, 1.2);
  Eigen::Vector3d position_amplitude = Eigen::Vector3d(0.5, 0.4, 0.2);
  Eigen::Vector3d position_frequency = Eigen::Vector3d(0.6, 0.5, 0.8);
  Eigen::Vector3d position_phase = Eigen::Vector3d(0.3, 1.1, -0.4);
  Eigen::Vector3d phi0 = Eigen::Vector3d(0.1, -0.2, 0.5);
  Eigen::Vector3d rotation_amplitude = Eigen::Vector3d(0.2, 0.15, 0.3);
  Eigen::Vector3d rotation_frequency = Eigen::Vector3d(0.5, 0.7, 0.4);
  Eigen::Vector3d rotation_phase = Eigen::Vector3d(0.0, 0.8, 2.0);

  MotionState at(double t) const {
    MotionState s;
    const Eigen::Vector3d arg = position_frequency * t + position_phase;
    const Eigen::Array3d w = position_frequency.array();
    s.p = p0 + (position_amplitude.array() * arg.array().sin()).matrix();
    s.v = (position_amplitude.array() * w * arg.array().cos()).matrix();
    s.a = (-position_amplitude.array() * w * w * arg.array().sin()).matrix();
    const Eigen::Vector3d rarg = rotation_frequency * t + rotation_phase;
    const Eigen::Vector3d phi = phi0 + (rotation_amplitude.array() * rarg.array().sin()).matrix();
    const Eigen::Vector3d phi_dot =
        (rotation_amplitude.array() * rotation_frequency.array() * rarg.array().cos()).matrix();
    s.q = expQuaternion(phi);
    s.angular_rate = rightJacobianSO3(phi) * phi_dot;
    return s;
  }

  void imu(double t, const Eigen::Vector3d& gravity, const Eigen::Vector3d& ba,
           const Eigen::Vector3d& bg, Eigen::Vector3d* acc, Eigen::Vector3d* gyr) const {
    const MotionState s = at(t);
    *acc = s.q.conjugate() * (s.a + gravity) + ba;
    *gyr = s.angular_rate + bg;
  }

  // Scales every amplitude-frequency pair to make the motion more or less vigorous.
  SmoothTrajectory scaled(double amplitude_scale, double frequency_scale) const {
    SmoothTrajectory out = *this;
    out.position_amplitude *= amplitude_scale;
    out.rotation_amplitude *= amplitude_scale;
    out.position_frequency *= frequency_scale;
    out.rotation_frequency *= frequency_scale;
    return out;
  }
};

}  // namespace testing_support
}  // namespace vins_estimator
