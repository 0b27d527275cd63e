// Radial-tangential ("plumb bob", Brown-Conrady) lens distortion on normalized image coordinates.
// Shared by the pinhole and MEI models. ROS-free, allocation-free.
#pragma once

#include <Eigen/Core>

namespace camera_model {

class RadialTangentialDistortion {
 public:
  RadialTangentialDistortion() = default;
  RadialTangentialDistortion(double k1, double k2, double p1, double p2)
      : k1_(k1), k2_(k2), p1_(p1), p2_(p2) {}

  bool isIdentity() const { return k1_ == 0.0 && k2_ == 0.0 && p1_ == 0.0 && p2_ == 0.0; }

  // Undistorted normalized point m -> distorted normalized point.
  Eigen::Vector2d distort(const Eigen::Vector2d& m) const;
  // Same, with the 2x2 Jacobian d(distorted)/d(m).
  Eigen::Vector2d distort(const Eigen::Vector2d& m, Eigen::Matrix2d& J) const;

  // Inverse of distort(): Newton's method on the distortion with its analytic Jacobian and a
  // backtracking line search, iterated to machine precision. A fixed small iteration count (the
  // usual fixed-point scheme) does not converge in the corners of strongly distorted images.
  // Outside the invertible region (where the model folds over) returns the best point found.
  Eigen::Vector2d undistort(const Eigen::Vector2d& m_distorted) const;

  double k1() const { return k1_; }
  double k2() const { return k2_; }
  double p1() const { return p1_; }
  double p2() const { return p2_; }

 private:
  double k1_ = 0.0;
  double k2_ = 0.0;
  double p1_ = 0.0;
  double p2_ = 0.0;
};

}  // namespace camera_model
