#include "camera_model/radtan_distortion.h"

#include <Eigen/LU>
#include <cmath>

namespace camera_model {

namespace {
// Residual small enough that the pixel error (residual x focal length) is far below 1e-9 px.
constexpr double kResidualTolerance = 1e-14;
constexpr double kStepTolerance = 1e-16;
constexpr int kMaxNewtonIterations = 50;
constexpr int kMaxBacktrackingHalvings = 30;
}  // namespace

Eigen::Vector2d RadialTangentialDistortion::distort(const Eigen::Vector2d& m) const {
  const double x = m.x();
  const double y = m.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1_ + k2_ * r2);
  return {x * radial + 2.0 * p1_ * x * y + p2_ * (r2 + 2.0 * x * x),
          y * radial + p1_ * (r2 + 2.0 * y * y) + 2.0 * p2_ * x * y};
}

Eigen::Vector2d RadialTangentialDistortion::distort(const Eigen::Vector2d& m,
                                                    Eigen::Matrix2d& J) const {
  const double x = m.x();
  const double y = m.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1_ + k2_ * r2);
  // d(radial)/dx = (2 k1 + 4 k2 r2) x, likewise for y.
  const double dradial_dr2 = k1_ + 2.0 * k2_ * r2;
  const double dradial_dx = 2.0 * dradial_dr2 * x;
  const double dradial_dy = 2.0 * dradial_dr2 * y;
  J(0, 0) = radial + x * dradial_dx + 2.0 * p1_ * y + 6.0 * p2_ * x;
  J(0, 1) = x * dradial_dy + 2.0 * p1_ * x + 2.0 * p2_ * y;
  J(1, 0) = y * dradial_dx + 2.0 * p1_ * x + 2.0 * p2_ * y;
  J(1, 1) = radial + y * dradial_dy + 6.0 * p1_ * y + 2.0 * p2_ * x;
  return {x * radial + 2.0 * p1_ * x * y + p2_ * (r2 + 2.0 * x * x),
          y * radial + p1_ * (r2 + 2.0 * y * y) + 2.0 * p2_ * x * y};
}

Eigen::Vector2d RadialTangentialDistortion::undistort(const Eigen::Vector2d& m_distorted) const {
  if (isIdentity() || !m_distorted.allFinite()) return m_distorted;
  Eigen::Vector2d m = m_distorted;  // distortion is a perturbation of the identity
  Eigen::Matrix2d J;
  Eigen::Vector2d residual = distort(m, J) - m_distorted;
  double residual_norm = residual.norm();
  for (int iteration = 0; iteration < kMaxNewtonIterations; ++iteration) {
    if (residual_norm < kResidualTolerance) break;
    const double det = J.determinant();
    if (!(std::abs(det) > 1e-300)) break;  // folded region: Newton has no direction
    const Eigen::Vector2d step = -(J.inverse() * residual);
    // Backtrack until the residual decreases, so far-out corners cannot diverge.
    double scale = 1.0;
    bool improved = false;
    for (int halving = 0; halving < kMaxBacktrackingHalvings; ++halving) {
      const Eigen::Vector2d candidate = m + scale * step;
      Eigen::Matrix2d J_candidate;
      const Eigen::Vector2d candidate_residual = distort(candidate, J_candidate) - m_distorted;
      const double candidate_norm = candidate_residual.norm();
      if (candidate_norm < residual_norm) {
        m = candidate;
        J = J_candidate;
        residual = candidate_residual;
        residual_norm = candidate_norm;
        improved = true;
        break;
      }
      scale *= 0.5;
    }
    if (!improved || scale * step.norm() < kStepTolerance) break;
  }
  return m;
}

}  // namespace camera_model
