#include "benchmark_publisher/frame_alignment.h"

#include <cmath>
#include <stdexcept>

#include <Eigen/SVD>

namespace benchmark_publisher {

Pose RigidTransform::apply(const Pose& pose) const {
  Pose result;
  result.position = rotation * pose.position + translation;
  result.orientation = (rotation * pose.orientation).normalized();
  return result;
}

GroundTruthSample RigidTransform::apply(const GroundTruthSample& sample) const {
  GroundTruthSample result = sample;
  result.position = rotation * sample.position + translation;
  result.orientation = (rotation * sample.orientation).normalized();
  result.velocity = rotation * sample.velocity;  // a world-frame vector: rotated, not shifted
  return result;
}

RigidTransform estimateAlignment(const std::vector<PosePair>& pairs, AlignmentMode mode) {
  if (pairs.empty()) throw std::invalid_argument("alignment needs at least one pose pair");

  // sum_i ||R R_gt_i - R_est_i||_F^2 = const - 2 trace(R^T M), with M = sum_i R_est_i R_gt_i^T.
  Eigen::Matrix3d correlation = Eigen::Matrix3d::Zero();
  Eigen::Vector3d mean_ground_truth = Eigen::Vector3d::Zero();
  Eigen::Vector3d mean_estimate = Eigen::Vector3d::Zero();
  for (const PosePair& pair : pairs) {
    correlation += pair.estimate.orientation.toRotationMatrix() *
                   pair.ground_truth.orientation.toRotationMatrix().transpose();
    mean_ground_truth += pair.ground_truth.position;
    mean_estimate += pair.estimate.position;
  }
  mean_ground_truth /= static_cast<double>(pairs.size());
  mean_estimate /= static_cast<double>(pairs.size());

  Eigen::Matrix3d rotation;
  if (mode == AlignmentMode::kYawAndTranslation) {
    // trace(Rz(yaw)^T M) = cos(yaw) (M00 + M11) + sin(yaw) (M10 - M01) + M22.
    const double cosine_weight = correlation(0, 0) + correlation(1, 1);
    const double sine_weight = correlation(1, 0) - correlation(0, 1);
    if (std::hypot(cosine_weight, sine_weight) < 1e-9 * static_cast<double>(pairs.size())) {
      throw std::invalid_argument(
          "yaw alignment undetermined: the relative rotations have no component about z");
    }
    const double yaw = std::atan2(sine_weight, cosine_weight);
    rotation = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  } else {
    // Closest rotation to M (orthogonal Procrustes), with the sign fixed to det = +1.
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(correlation,
                                                Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d sign_fix = Eigen::Matrix3d::Identity();
    sign_fix(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
    rotation = svd.matrixU() * sign_fix * svd.matrixV().transpose();
  }

  RigidTransform transform;
  transform.rotation = Eigen::Quaterniond(rotation).normalized();
  transform.translation = mean_estimate - rotation * mean_ground_truth;
  return transform;
}

}  // namespace benchmark_publisher
