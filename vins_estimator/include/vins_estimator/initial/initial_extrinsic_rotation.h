// Online calibration of the camera->IMU rotation R_bc from rotations alone (notes section 4.1;
// used when estimate_extrinsic = 2). For every pair of consecutive frames k, k+1 the camera
// rotation R_{c_k c_{k+1}} (five-point on the tracked features) and the gyro rotation
// R_{b_k b_{k+1}} (preintegration deltaQ) satisfy the hand-eye equation
//     q_b (x) q_bc = q_bc (x) q_c   <=>   (L(q_b) - R(q_c)) q_bc = 0
// (L, R: quaternion product matrices). Stacking all pairs, q_bc is the right singular vector of
// the smallest singular value. Pairs are weighted robustly: a pair whose camera rotation
// disagrees with the one the current estimate predicts, R_bc^T R_b R_bc, by an angle a above
// huber_threshold_deg gets weight huber_threshold_deg / a (a few iterations of reweighting).
#pragma once

#include "vins_estimator/initial/relative_pose.h"
#include "vins_estimator/window_size.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <utility>
#include <vector>

namespace vins_estimator {

struct ExtrinsicRotationOptions {
  int min_rotation_pairs = kWindowSize;  // pairs needed before an estimate is accepted
  // Observability: the second smallest singular value of the stacked system must exceed this
  // (otherwise the null space is not 1-D: the motion did not rotate about two axes enough).
  double min_second_singular_value = 0.25;
  double huber_threshold_deg = 5.0;
  int reweighting_iterations = 3;
  RelativePoseOptions relative_pose;  // for the camera rotation from correspondences

  void validate() const;  // throws std::invalid_argument naming the bad field
};

struct ExtrinsicRotationEstimate {
  bool converged = false;  // enough pairs and well-conditioned: R_bc can be used
  std::string reason;      // why not (yet)
  Eigen::Matrix3d R_bc = Eigen::Matrix3d::Identity();  // current best estimate
  double second_singular_value = 0.0;
  int pair_count = 0;
};

class InitialExtrinsicRotation {
 public:
  using PointPair = std::pair<Eigen::Vector3d, Eigen::Vector3d>;

  explicit InitialExtrinsicRotation(
      const ExtrinsicRotationOptions& options = ExtrinsicRotationOptions());

  // One pair of consecutive frames: the normalized correspondences (frame k, frame k+1) and the
  // gyro rotation of the interval, R_{b_k b_{k+1}}. A pair whose camera rotation cannot be
  // estimated is skipped (the estimate's reason says why) and the previous estimate is returned.
  ExtrinsicRotationEstimate addFramePair(const std::vector<PointPair>& correspondences,
                                         const Eigen::Quaterniond& imu_rotation);
  // The same with a known camera rotation R_{c_k c_{k+1}}. Non-finite input is skipped.
  ExtrinsicRotationEstimate addRotationPair(const Eigen::Quaterniond& camera_rotation,
                                            const Eigen::Quaterniond& imu_rotation);

  const ExtrinsicRotationEstimate& estimate() const { return estimate_; }
  void reset();

 private:
  void solve();

  ExtrinsicRotationOptions options_;
  std::vector<Eigen::Quaterniond> camera_rotations_;
  std::vector<Eigen::Quaterniond> imu_rotations_;
  ExtrinsicRotationEstimate estimate_;
};

}  // namespace vins_estimator
