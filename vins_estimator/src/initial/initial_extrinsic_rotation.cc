#include "vins_estimator/initial/initial_extrinsic_rotation.h"

#include "vins_estimator/so3.h"

#include <Eigen/SVD>
#include <cmath>
#include <stdexcept>

namespace vins_estimator {

namespace {

// Same rotation, real part >= 0. The hand-eye equation is linear in the quaternions, so both
// sides must use the same sign convention: conjugation keeps the real part, hence the true
// q_c = q_bc^-1 q_b q_bc has the sign of q_b's real part.
Eigen::Quaterniond canonical(const Eigen::Quaterniond& q) {
  const Eigen::Quaterniond n = q.normalized();
  return n.w() < 0.0 ? Eigen::Quaterniond(-n.coeffs()) : n;
}

bool isFiniteQuaternion(const Eigen::Quaterniond& q) {
  return q.coeffs().allFinite() && q.coeffs().norm() > 1e-9;
}

constexpr double kRadToDeg = 180.0 / M_PI;

}  // namespace

void ExtrinsicRotationOptions::validate() const {
  auto require = [](bool ok, const std::string& message) {
    if (!ok) throw std::invalid_argument("ExtrinsicRotationOptions: " + message);
  };
  require(min_rotation_pairs >= 3, "min_rotation_pairs must be >= 3");
  require(std::isfinite(min_second_singular_value) && min_second_singular_value >= 0.0,
          "min_second_singular_value must be finite and >= 0");
  require(std::isfinite(huber_threshold_deg) && huber_threshold_deg > 0.0,
          "huber_threshold_deg must be finite and > 0");
  require(reweighting_iterations >= 1, "reweighting_iterations must be >= 1");
}

InitialExtrinsicRotation::InitialExtrinsicRotation(const ExtrinsicRotationOptions& options)
    : options_(options) {
  options_.validate();
  reset();
}

void InitialExtrinsicRotation::reset() {
  camera_rotations_.clear();
  imu_rotations_.clear();
  estimate_ = ExtrinsicRotationEstimate();
  estimate_.reason = "no rotation pairs yet";
}

ExtrinsicRotationEstimate InitialExtrinsicRotation::addFramePair(
    const std::vector<PointPair>& correspondences, const Eigen::Quaterniond& imu_rotation) {
  const RelativePoseResult pose = estimateRelativePose(correspondences, options_.relative_pose);
  if (!pose.success) {
    ExtrinsicRotationEstimate skipped = estimate_;
    skipped.converged = false;
    skipped.reason = "frame pair skipped: camera rotation unavailable (" + pose.reason + ")";
    return skipped;
  }
  // pose.R maps the first camera into the second; R_{c_k c_{k+1}} is its inverse.
  return addRotationPair(Eigen::Quaterniond(pose.R.transpose()), imu_rotation);
}

ExtrinsicRotationEstimate InitialExtrinsicRotation::addRotationPair(
    const Eigen::Quaterniond& camera_rotation, const Eigen::Quaterniond& imu_rotation) {
  if (!isFiniteQuaternion(camera_rotation) || !isFiniteQuaternion(imu_rotation)) {
    ExtrinsicRotationEstimate skipped = estimate_;
    skipped.converged = false;
    skipped.reason = "rotation pair skipped: non-finite or zero quaternion";
    return skipped;
  }
  camera_rotations_.push_back(canonical(camera_rotation));
  imu_rotations_.push_back(canonical(imu_rotation));
  solve();
  return estimate_;
}

void InitialExtrinsicRotation::solve() {
  const int n = static_cast<int>(camera_rotations_.size());
  Eigen::MatrixXd A(4 * n, 4);
  Eigen::Quaterniond q_bc = Eigen::Quaterniond(estimate_.R_bc);
  Eigen::Vector4d singular_values = Eigen::Vector4d::Zero();
  for (int iteration = 0; iteration < options_.reweighting_iterations; ++iteration) {
    for (int k = 0; k < n; ++k) {
      // Residual angle of this pair under the current estimate -> Huber-like weight.
      const Eigen::Quaterniond predicted_camera = q_bc.conjugate() * imu_rotations_[k] * q_bc;
      const double angle_deg =
          logQuaternion(predicted_camera.conjugate() * camera_rotations_[k]).norm() * kRadToDeg;
      const double weight =
          angle_deg > options_.huber_threshold_deg ? options_.huber_threshold_deg / angle_deg : 1.0;
      A.middleRows<4>(4 * k) = weight * (quaternionLeftMatrix(imu_rotations_[k]) -
                                         quaternionRightMatrix(camera_rotations_[k]));
    }
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
    const Eigen::Vector4d x = svd.matrixV().col(3);  // [w, x, y, z]
    q_bc = canonical(Eigen::Quaterniond(x(0), x(1), x(2), x(3)));
    singular_values = svd.singularValues();
  }

  estimate_.R_bc = q_bc.toRotationMatrix();
  estimate_.pair_count = n;
  estimate_.second_singular_value = singular_values(2);
  estimate_.converged = false;
  if (n < options_.min_rotation_pairs) {
    estimate_.reason = "only " + std::to_string(n) + " rotation pairs (need " +
                       std::to_string(options_.min_rotation_pairs) + ")";
  } else if (!(singular_values(2) > options_.min_second_singular_value)) {
    estimate_.reason = "rotation excitation too weak: second smallest singular value " +
                       std::to_string(singular_values(2)) + " <= " +
                       std::to_string(options_.min_second_singular_value);
  } else {
    estimate_.converged = true;
    estimate_.reason.clear();
  }
}

}  // namespace vins_estimator
