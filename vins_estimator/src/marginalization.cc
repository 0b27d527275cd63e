#include "vins_estimator/marginalization.h"

#include "vins_estimator/factor/pose_manifold.h"
#include "vins_estimator/normal_equations.h"
#include "vins_estimator/state_layout.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <exception>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace vins_estimator {

namespace {

// Eigenvalues of the dropped block and LDL^T pivots of the prior at or below this are treated as
// zero (unobservable directions), as the original treats eigenvalues.
constexpr double kZeroCurvatureThreshold = 1e-8;

// The dropped one-dimensional parameters (columns < m) that share no Hessian entry with each
// other: eliminating them is a diagonal inverse. `remaining` lists every other column in order
// (the other dropped ones first, then the kept ones), the layout the rest of the Schur expects.
struct ScalarElimination {
  std::vector<int> eliminated;
  std::vector<int> remaining;
};

ScalarElimination splitDiagonalScalars(const Eigen::MatrixXd& H,
                                       const std::vector<int>& scalar_columns, int total) {
  ScalarElimination result;
  std::vector<bool> eliminated(total, false);
  for (int column : scalar_columns) {
    bool coupled = false;
    for (int other : result.eliminated) {
      if (H(column, other) != 0.0 || H(other, column) != 0.0) {
        coupled = true;
        break;
      }
    }
    if (!coupled) {
      result.eliminated.push_back(column);
      eliminated[column] = true;
    }
  }
  for (int column = 0; column < total; ++column) {
    if (!eliminated[column]) result.remaining.push_back(column);
  }
  return result;
}

}  // namespace

MarginalizationInfo::MarginalizationInfo(int num_threads)
    : num_threads_(std::max(1, num_threads)) {}

void MarginalizationInfo::addResidualBlock(std::shared_ptr<const ceres::CostFunction> cost,
                                           std::shared_ptr<const ceres::LossFunction> loss,
                                           std::vector<double*> parameter_blocks,
                                           std::vector<int> drop_indices) {
  if (marginalized_) {
    throw std::logic_error("MarginalizationInfo: addResidualBlock after marginalize()");
  }
  if (!cost) throw std::invalid_argument("MarginalizationInfo: null cost function");
  const std::vector<int32_t>& sizes = cost->parameter_block_sizes();
  if (sizes.size() != parameter_blocks.size()) {
    std::ostringstream msg;
    msg << "MarginalizationInfo: cost function expects " << sizes.size()
        << " parameter blocks, got " << parameter_blocks.size();
    throw std::invalid_argument(msg.str());
  }
  for (int index : drop_indices) {
    if (index < 0 || index >= static_cast<int>(parameter_blocks.size())) {
      throw std::invalid_argument("MarginalizationInfo: drop index " + std::to_string(index) +
                                  " out of range");
    }
  }
  for (size_t k = 0; k < parameter_blocks.size(); ++k) {
    double* address = parameter_blocks[k];
    if (address == nullptr) {
      throw std::invalid_argument("MarginalizationInfo: null parameter block");
    }
    auto it = blocks_.find(address);
    if (it == blocks_.end()) {
      BlockInfo info;
      info.size = sizes[k];
      info.tangent_size = sizes[k] == kPoseSize ? kPoseTangentSize : sizes[k];
      it = blocks_.emplace(address, info).first;
      block_order_.push_back(address);
    } else if (it->second.size != sizes[k]) {
      std::ostringstream msg;
      msg << "MarginalizationInfo: parameter block " << static_cast<const void*>(address)
          << " added with size " << sizes[k] << " and before with size " << it->second.size;
      throw std::invalid_argument(msg.str());
    }
  }
  for (int index : drop_indices) blocks_[parameter_blocks[index]].dropped = true;
  terms_.push_back(Term{std::move(cost), std::move(loss), std::move(parameter_blocks),
                        std::move(drop_indices)});
}

void MarginalizationInfo::accumulateTerms(size_t begin, size_t end, Eigen::MatrixXd* H,
                                          Eigen::VectorXd* b) const {
  // Fills the upper triangle of H and b = J^T r; marginalize() mirrors H and negates b.
  const PoseManifold pose_manifold;
  Eigen::Matrix<double, kPoseSize, kPoseTangentSize, Eigen::RowMajor> plus_jacobian;
  Eigen::VectorXd residual;
  std::vector<double> ambient, tangent;
  std::vector<double*> jacobian_ptrs;
  std::vector<normal_equations::JacobianBlock> jacobian_blocks;
  normal_equations::Accumulator accumulator;
  const int ld = static_cast<int>(H->rows());
  for (size_t t = begin; t < end; ++t) {
    const Term& term = terms_[t];
    const std::vector<int32_t>& sizes = term.cost->parameter_block_sizes();
    const int rows = term.cost->num_residuals();
    int ambient_size = 0, tangent_size = 0;
    for (int32_t size : sizes) {
      ambient_size += rows * size;
      tangent_size += rows * (size == kPoseSize ? kPoseTangentSize : size);
    }
    residual.resize(rows);
    ambient.resize(ambient_size);
    tangent.resize(tangent_size);
    jacobian_ptrs.resize(sizes.size());
    for (size_t k = 0, offset = 0; k < sizes.size(); offset += rows * sizes[k], ++k) {
      jacobian_ptrs[k] = ambient.data() + offset;
    }
    if (!term.cost->Evaluate(term.blocks.data(), residual.data(), jacobian_ptrs.data()) ||
        !residual.allFinite()) {
      throw std::runtime_error("MarginalizationInfo: residual block " + std::to_string(t) +
                               " failed to evaluate at the linearization point");
    }
    std::optional<normal_equations::RobustCorrection> correction;
    if (term.loss) {
      double rho[3];
      const double squared_norm = residual.squaredNorm();
      term.loss->Evaluate(squared_norm, rho);
      correction.emplace(rho, squared_norm);
    }
    // Tangent Jacobians: J_ambient * PlusJacobian for poses, robustified.
    jacobian_blocks.clear();
    for (size_t k = 0, offset = 0; k < sizes.size(); ++k) {
      const BlockInfo& info = blocks_.at(term.blocks[k]);
      double* J = tangent.data() + offset;
      if (sizes[k] == kPoseSize) {
        pose_manifold.PlusJacobian(term.blocks[k], plus_jacobian.data());
        Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, kPoseTangentSize, Eigen::RowMajor>>(
            J, rows, kPoseTangentSize) =
            Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, kPoseSize, Eigen::RowMajor>>(
                jacobian_ptrs[k], rows, kPoseSize) *
            plus_jacobian;
      } else {
        std::copy(jacobian_ptrs[k], jacobian_ptrs[k] + rows * sizes[k], J);
      }
      if (correction) correction->correctJacobian(residual, J, info.tangent_size);
      jacobian_blocks.push_back({J, info.tangent_size, info.tangent_offset});
      offset += rows * info.tangent_size;
    }
    if (correction) correction->correctResidual(residual);
    accumulator.add(jacobian_blocks, rows, residual.data(), H->data(), ld, b->data());
  }
}

void MarginalizationInfo::marginalize() {
  if (marginalized_) throw std::logic_error("MarginalizationInfo: marginalize() called twice");

  // Layout: dropped blocks first, then kept, each in first-appearance order.
  int offset = 0;
  std::vector<int> dropped_scalar_columns;  // inverse depths, typically
  for (double* address : block_order_) {
    BlockInfo& info = blocks_[address];
    if (!info.dropped) continue;
    info.tangent_offset = offset;
    if (info.tangent_size == 1) dropped_scalar_columns.push_back(offset);
    offset += info.tangent_size;
  }
  dropped_tangent_size_ = offset;
  kept_blocks_.clear();
  for (double* address : block_order_) {
    BlockInfo& info = blocks_[address];
    if (info.dropped) continue;
    info.tangent_offset = offset;
    KeptBlock kept;
    kept.address = address;
    kept.size = info.size;
    kept.tangent_size = info.tangent_size;
    kept.tangent_offset = offset - dropped_tangent_size_;
    kept.linearization_point.assign(address, address + info.size);
    kept_blocks_.push_back(std::move(kept));
    offset += info.tangent_size;
  }
  kept_tangent_size_ = offset - dropped_tangent_size_;
  if (kept_tangent_size_ == 0) {
    throw std::logic_error("MarginalizationInfo: every parameter block is dropped; no prior");
  }

  // H and b in parallel: contiguous chunks per thread, summed in chunk order (deterministic).
  const int total = offset;
  const size_t num_terms = terms_.size();
  const size_t num_threads =
      std::max<size_t>(1, std::min<size_t>(static_cast<size_t>(num_threads_), num_terms));
  std::vector<Eigen::MatrixXd> thread_H(num_threads, Eigen::MatrixXd::Zero(total, total));
  std::vector<Eigen::VectorXd> thread_b(num_threads, Eigen::VectorXd::Zero(total));
  if (num_threads == 1) {
    // In the caller's thread: a thread per prior costs a stack and a malloc arena whose freed
    // pages go back to the kernel and fault in again next time.
    accumulateTerms(0, num_terms, &thread_H[0], &thread_b[0]);
  } else {
    std::vector<std::exception_ptr> errors(num_threads);
    std::vector<std::thread> workers;
    for (size_t t = 0; t < num_threads; ++t) {
      const size_t begin = t * num_terms / num_threads;
      const size_t end = (t + 1) * num_terms / num_threads;
      workers.emplace_back([this, begin, end, t, &thread_H, &thread_b, &errors] {
        try {
          accumulateTerms(begin, end, &thread_H[t], &thread_b[t]);
        } catch (...) {
          errors[t] = std::current_exception();
        }
      });
    }
    for (std::thread& w : workers) w.join();
    for (const std::exception_ptr& e : errors) {
      if (e) std::rethrow_exception(e);
    }
  }
  Eigen::MatrixXd H = std::move(thread_H[0]);
  Eigen::VectorXd b = std::move(thread_b[0]);
  for (size_t t = 1; t < num_threads; ++t) {
    H += thread_H[t];
    b += thread_b[t];
  }
  normal_equations::mirrorUpperTriangle(H);
  b = -b;  // accumulated as J^T r; the system is H dx = -J^T r

  // Schur complement onto the kept blocks, with a pseudo-inverse of the dropped block. The
  // dropped inverse depths (one-dimensional blocks no residual shares) form a diagonal part of
  // H_mm: they are eliminated first, exactly and cheaply; the rest (the frame's pose and speed /
  // biases) through an eigen-decomposition that zeroes unobservable directions.
  const int m = dropped_tangent_size_;
  const int n = kept_tangent_size_;
  const ScalarElimination scalars = splitDiagonalScalars(H, dropped_scalar_columns, total);
  if (!scalars.eliminated.empty()) {
    const std::vector<int>& d = scalars.eliminated;
    const std::vector<int>& rest = scalars.remaining;
    Eigen::VectorXd inverse_diagonal(d.size());
    for (size_t k = 0; k < d.size(); ++k) {
      const double value = H(d[k], d[k]);
      inverse_diagonal(k) = value > kZeroCurvatureThreshold ? 1.0 / value : 0.0;
    }
    const Eigen::MatrixXd H_rd = H(rest, d);
    const Eigen::MatrixXd W = H_rd * inverse_diagonal.asDiagonal();
    Eigen::MatrixXd H_reduced = H(rest, rest);
    H_reduced.noalias() -= W * H_rd.transpose();
    Eigen::VectorXd b_reduced = b(rest);
    b_reduced.noalias() -= W * b(d);
    H = std::move(H_reduced);
    b = std::move(b_reduced);
  }
  const int m_dense = m - static_cast<int>(scalars.eliminated.size());
  if (m_dense > 0) {
    const Eigen::MatrixXd Hmm =
        0.5 * (H.topLeftCorner(m_dense, m_dense) + H.topLeftCorner(m_dense, m_dense).transpose());
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig_mm(Hmm);
    const Eigen::VectorXd inv_values =
        (eig_mm.eigenvalues().array() > kZeroCurvatureThreshold)
            .select(eig_mm.eigenvalues().array().inverse(), 0.0);
    const Eigen::MatrixXd Hmm_inv =
        eig_mm.eigenvectors() * inv_values.asDiagonal() * eig_mm.eigenvectors().transpose();
    const Eigen::MatrixXd Hrm_Hmm_inv = H.bottomLeftCorner(n, m_dense) * Hmm_inv;
    schur_hessian_ = H.bottomRightCorner(n, n) - Hrm_Hmm_inv * H.topRightCorner(m_dense, n);
    schur_b_ = b.tail(n) - Hrm_Hmm_inv * b.head(m_dense);
  } else {
    schur_hessian_ = H.bottomRightCorner(n, n);
    schur_b_ = b.tail(n);
  }
  schur_hessian_ = 0.5 * (schur_hessian_ + schur_hessian_.transpose()).eval();

  // Square-root form of the prior from a pivoted LDL^T of the Schur complement (robust for a
  // positive semi-definite matrix, ~25x cheaper than an eigen-decomposition at this size):
  //   A = P^T L D L^T P = J_p^T J_p with J_p = D^1/2 L^T P,
  //   b' = -J_p^T r_p gives r_p = -D^-1/2 L^-1 P b'.
  // Pivots at or below the threshold are the gauge / unobserved directions: dropped.
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(schur_hessian_);
  const Eigen::ArrayXd pivots = ldlt.vectorD().array();
  const Eigen::ArrayXd sqrt_pivots = (pivots > kZeroCurvatureThreshold).select(pivots.sqrt(), 0.0);
  const Eigen::ArrayXd inv_sqrt_pivots =
      (pivots > kZeroCurvatureThreshold).select(pivots.sqrt().inverse(), 0.0);
  // L^T P: the permutation applied as column swaps (a dense product with P costs n^3). With P
  // the matrix (transpositionsP() * I), Eigen's M * transpositionsP() applies the swaps in the
  // other order: M * P is M * transpositionsP().transpose() (checked against the dense product).
  Eigen::MatrixXd Lt_P = ldlt.matrixL().transpose();
  Lt_P = Lt_P * ldlt.transpositionsP().transpose();
  linearized_jacobian_ = sqrt_pivots.matrix().asDiagonal() * Lt_P;
  const Eigen::VectorXd forward = ldlt.matrixL().solve(ldlt.transpositionsP() * schur_b_);
  linearized_residual_ = -(inv_sqrt_pivots.matrix().asDiagonal() * forward);
  // J_p^T J_p, once per prior: the window solver's Gauss-Newton Hessian of the prior is this
  // matrix with the pose-rotation rows and columns transformed (MarginalizationFactor). It is
  // the Schur complement without the dropped pivots' terms: A - sum_k d_k u_k u_k^T with
  // u_k = (L^T P) row k, O(n^2) per dropped pivot instead of the n^3 product J_p^T J_p.
  linearized_hessian_ = schur_hessian_;
  for (int k = 0; k < static_cast<int>(pivots.size()); ++k) {
    if (pivots(k) > kZeroCurvatureThreshold) continue;
    const Eigen::RowVectorXd u = Lt_P.row(k);
    linearized_hessian_.noalias() -= pivots(k) * (u.transpose() * u);
  }
  marginalized_ = true;
}

std::vector<double*> MarginalizationInfo::keptParameterBlocks(const AddressShift& shift) const {
  std::vector<double*> result;
  result.reserve(kept_blocks_.size());
  for (size_t k = 0; k < kept_blocks_.size(); ++k) {
    const auto it = shift.find(kept_blocks_[k].address);
    if (it == shift.end()) {
      std::ostringstream msg;
      msg << "MarginalizationInfo: kept block #" << k << " (size " << kept_blocks_[k].size
          << ", address " << static_cast<const void*>(kept_blocks_[k].address)
          << ") has no entry in the address shift";
      throw std::out_of_range(msg.str());
    }
    result.push_back(it->second);
  }
  return result;
}

std::vector<double*> MarginalizationInfo::keptParameterBlocks() const {
  std::vector<double*> result;
  result.reserve(kept_blocks_.size());
  for (const KeptBlock& kept : kept_blocks_) result.push_back(kept.address);
  return result;
}

}  // namespace vins_estimator
