#include "vins_estimator/factor/marginalization_factor.h"

#include "vins_estimator/factor/pose_manifold.h"
#include "vins_estimator/state_layout.h"

#include <stdexcept>

namespace vins_estimator {

MarginalizationFactor::MarginalizationFactor(const MarginalizationInfo& info)
    : jacobian_(info.linearizedJacobian()),
      hessian_(info.linearizedHessian()),
      residual_(info.linearizedResidual()) {
  if (!info.isMarginalized()) {
    throw std::logic_error("MarginalizationFactor: the MarginalizationInfo is not marginalized");
  }
  for (const MarginalizationInfo::KeptBlock& kept : info.keptBlocks()) {
    blocks_.push_back(
        Block{kept.size, kept.tangent_size, kept.tangent_offset, kept.linearization_point});
    mutable_parameter_block_sizes()->push_back(kept.size);
  }
  set_num_residuals(info.keptTangentSize());
}

void MarginalizationFactor::gaussNewtonHessian(double const* const* parameters,
                                               Eigen::MatrixXd* hessian) const {
  // J = J_p M, M = I but for the rotation part of each pose block (Jr^-1 of x (-) x0, as in
  // Evaluate): J^T J = M^T (J_p^T J_p) M, applied 3 columns and 3 rows at a time.
  *hessian = hessian_;
  for (size_t k = 0; k < blocks_.size(); ++k) {
    const Block& block = blocks_[k];
    if (block.size != kPoseSize) continue;
    const Eigen::Matrix3d R =
        PoseManifold::minusTangentJacobian(parameters[k], block.linearization_point.data())
            .bottomRightCorner<3, 3>();
    const int c = block.tangent_offset + 3;
    hessian->middleCols<3>(c) = (hessian->middleCols<3>(c) * R).eval();
    hessian->middleRows<3>(c) = (R.transpose() * hessian->middleRows<3>(c)).eval();
  }
}

bool MarginalizationFactor::Evaluate(double const* const* parameters, double* residuals,
                                     double** jacobians) const {
  const PoseManifold pose_manifold;
  const int n = static_cast<int>(residual_.size());
  Eigen::Map<Eigen::VectorXd> r(residuals, n);
  r = residual_;
  for (size_t k = 0; k < blocks_.size(); ++k) {
    const Block& block = blocks_[k];
    const double* x = parameters[k];
    const double* x0 = block.linearization_point.data();
    if (block.size == kPoseSize) {
      double dx[kPoseTangentSize];
      pose_manifold.Minus(x, x0, dx);
      for (int c = 0; c < kPoseTangentSize; ++c) {
        r += jacobian_.col(block.tangent_offset + c) * dx[c];
      }
    } else {
      for (int c = 0; c < block.size; ++c) {
        r += jacobian_.col(block.tangent_offset + c) * (x[c] - x0[c]);
      }
    }
  }
  if (!r.allFinite()) return false;
  if (jacobians == nullptr) return true;

  using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  for (size_t k = 0; k < blocks_.size(); ++k) {
    if (jacobians[k] == nullptr) continue;
    const Block& block = blocks_[k];
    Eigen::Map<RowMajorMatrix> J(jacobians[k], n, block.size);
    if (block.size == kPoseSize) {
      const Eigen::Matrix<double, kPoseTangentSize, kPoseTangentSize> minus_jacobian =
          PoseManifold::minusTangentJacobian(parameters[k], block.linearization_point.data());
      J.leftCols<3>() = jacobian_.middleCols<3>(block.tangent_offset);
      J.middleCols<3>(3).noalias() = jacobian_.middleCols<3>(block.tangent_offset + 3) *
                                     minus_jacobian.bottomRightCorner<3, 3>();
      J.col(kPoseTangentSize).setZero();
    } else {
      J = jacobian_.middleCols(block.tangent_offset, block.size);
    }
  }
  return true;
}

}  // namespace vins_estimator
