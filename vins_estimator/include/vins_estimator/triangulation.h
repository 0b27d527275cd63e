// Linear (DLT) triangulation of one point from two or more calibrated views.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

namespace vins_estimator {

struct TriangulationView {
  // Reference frame -> this camera: X_camera = R_cw * X_reference + t_cw.
  Eigen::Matrix3d R_cw = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_cw = Eigen::Vector3d::Zero();
  // Observed direction in this camera, e.g. the normalized point (x, y, 1); any length > 0.
  Eigen::Vector3d ray = Eigen::Vector3d::UnitZ();
};

// Homogeneous DLT: each view adds the rows of [r]x [R_cw | t_cw] X = 0 with the ray r scaled to
// unit length (so every view weighs the same); X is the right singular vector of the smallest
// singular value. Returns the point in the reference frame, or std::nullopt with fewer than two
// views, non-finite input, a zero ray, an undetermined depth (all views from one centre), or a
// solution at infinity (parallel rays). Cheirality is
// NOT checked: callers test the depth they need.
std::optional<Eigen::Vector3d> triangulateDlt(const std::vector<TriangulationView>& views);

}  // namespace vins_estimator
