#include "vins_estimator/schur_dogleg_solver.h"

#include <ceres/cost_function.h>
#include <ceres/loss_function.h>
#include <ceres/manifold.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "vins_estimator/dense_cholesky.h"
#include "vins_estimator/normal_equations.h"

namespace vins_estimator {

namespace {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using ConstRowMap = Eigen::Map<const RowMatrix>;
using RowMap = Eigen::Map<RowMatrix>;

double clampDiagonal(double value, const SchurDoglegOptions& o) {
  return std::min(std::max(value, o.min_diagonal), o.max_diagonal);
}

// A solve that could not do its job says why (SolveOutcome::failure).
SchurDoglegSummary withFailure(SchurDoglegSummary summary) {
  if (!summary.usable) {
    summary.failure = "unusable result: " + summary.message;
  } else if (summary.linear_solver_failed) {
    summary.failure = "linear solver failure: " + summary.message + " after " +
                      std::to_string(summary.successful_steps) + " successful steps";
  }
  return summary;
}

}  // namespace

int SchurDoglegSolver::blockIndex(const double* x) const {
  const auto it = index_.find(x);
  if (it == index_.end()) {
    throw std::invalid_argument("SchurDoglegSolver: a residual uses a parameter block never added");
  }
  return it->second;
}

void SchurDoglegSolver::addParameterBlock(double* x, int size, const ceres::Manifold* manifold) {
  if (x == nullptr || size < 1) {
    throw std::invalid_argument("SchurDoglegSolver: bad parameter block");
  }
  if (index_.count(x)) {
    throw std::invalid_argument("SchurDoglegSolver: parameter block added twice");
  }
  if (manifold && manifold->AmbientSize() != size) {
    throw std::invalid_argument("SchurDoglegSolver: manifold size does not match the block size");
  }
  Block b;
  b.x = x;
  b.size = size;
  b.tangent_size = manifold ? manifold->TangentSize() : size;
  b.manifold = manifold;
  index_[x] = static_cast<int>(blocks_.size());
  blocks_.push_back(b);
  prepared_ = false;
}

void SchurDoglegSolver::addEliminatedBlock(double* x) {
  addParameterBlock(x, 1);
  blocks_.back().eliminated = true;
}

void SchurDoglegSolver::setParameterBlockConstant(double* x) {
  blocks_[blockIndex(x)].constant = true;
  prepared_ = false;
}

void SchurDoglegSolver::addResidualBlock(const ceres::CostFunction* cost,
                                         const ceres::LossFunction* loss,
                                         const std::vector<double*>& blocks) {
  if (cost == nullptr) throw std::invalid_argument("SchurDoglegSolver: null cost function");
  const std::vector<int32_t>& sizes = cost->parameter_block_sizes();
  if (sizes.size() != blocks.size()) {
    throw std::invalid_argument(
        "SchurDoglegSolver: the cost function expects another number of blocks");
  }
  ResidualBlock r;
  r.cost = cost;
  r.loss = loss;
  r.num_residuals = cost->num_residuals();
  r.first_slot = static_cast<int>(slot_block_.size());
  r.num_blocks = static_cast<int>(blocks.size());
  // Slots are appended in place (a vector per residual cost one allocation per block in every
  // window solve) and taken back if a block is refused.
  try {
    for (size_t k = 0; k < blocks.size(); ++k) {
      const int b = blockIndex(blocks[k]);
      if (blocks_[b].size != sizes[k]) {
        throw std::invalid_argument(
            "SchurDoglegSolver: a block's size differs from the cost function's");
      }
      if (blocks_[b].eliminated) {
        if (r.landmark_slot >= 0) {
          throw std::invalid_argument(
              "SchurDoglegSolver: a residual touches two eliminated blocks");
        }
        r.landmark_slot = r.first_slot + static_cast<int>(k);
      }
      slot_block_.push_back(b);
    }
  } catch (...) {
    slot_block_.resize(static_cast<size_t>(r.first_slot));
    throw;
  }
  residuals_.push_back(r);
  prepared_ = false;
}

void SchurDoglegSolver::prepare() {
  camera_size_ = 0;
  num_landmarks_ = 0;
  int state_size = 0, plus_size = 0;
  for (Block& b : blocks_) {
    b.state_offset = state_size;
    state_size += b.size;
    b.plus_jacobian_offset = -1;
    b.offset = -1;
    if (b.constant) continue;
    if (b.eliminated) {
      b.offset = num_landmarks_++;
    } else {
      b.offset = camera_size_;
      camera_size_ += b.tangent_size;
    }
    if (b.manifold) {
      b.plus_jacobian_offset = plus_size;
      plus_size += b.size * b.tangent_size;
    }
  }
  candidate_state_.assign(state_size, 0.0);

  // Slots: Jacobian offsets, parameter pointers; landmarks: their camera blocks.
  const size_t slots = slot_block_.size();
  slot_jacobian_offset_.assign(slots, -1);
  slot_coupling_offset_.assign(slots, -1);
  current_pointers_.resize(slots);
  candidate_pointers_.resize(slots);
  std::vector<std::vector<int>> landmark_blocks(num_landmarks_);
  int residual_size = 0, jacobian_size = 0, ambient_size = 0, max_blocks = 0;
  for (ResidualBlock& r : residuals_) {
    r.hessian_provider =
        r.loss ? nullptr : dynamic_cast<const GaussNewtonHessianProvider*>(r.cost);
    r.residual_offset = residual_size;
    residual_size += r.num_residuals;
    r.landmark = -1;
    int ambient = 0;
    for (int slot = r.first_slot; slot < r.first_slot + r.num_blocks; ++slot) {
      const Block& b = blocks_[slot_block_[slot]];
      current_pointers_[slot] = b.x;
      candidate_pointers_[slot] = candidate_state_.data() + b.state_offset;
      if (b.constant) continue;
      slot_jacobian_offset_[slot] = jacobian_size;
      jacobian_size += r.num_residuals * b.tangent_size;
      if (b.manifold) ambient += r.num_residuals * b.size;  // the others are written in place
      if (b.eliminated) r.landmark = b.offset;
    }
    ambient_size = std::max(ambient_size, ambient);
    max_blocks = std::max(max_blocks, r.num_blocks);
    if (r.landmark < 0) continue;
    std::vector<int>& row = landmark_blocks[r.landmark];
    for (int slot = r.first_slot; slot < r.first_slot + r.num_blocks; ++slot) {
      const Block& b = blocks_[slot_block_[slot]];
      if (b.constant || b.eliminated) continue;
      if (std::find(row.begin(), row.end(), slot_block_[slot]) == row.end()) {
        row.push_back(slot_block_[slot]);
      }
    }
  }
  // Each landmark's coupling row in the order of the reduced system's columns: its Schur
  // complement term is then an upper triangle block by block.
  landmarks_.assign(num_landmarks_, Landmark());
  int coupling_size = 0;
  for (int l = 0; l < num_landmarks_; ++l) {
    std::vector<int>& row = landmark_blocks[l];
    std::sort(row.begin(), row.end(),
              [this](int a, int b) { return blocks_[a].offset < blocks_[b].offset; });
    Landmark& lm = landmarks_[l];
    lm.coupling_offset = coupling_size;
    lm.blocks.reserve(row.size());
    for (int b : row) {
      lm.blocks.push_back({blocks_[b].offset, blocks_[b].tangent_size,
                           coupling_size - lm.coupling_offset});
      coupling_size += blocks_[b].tangent_size;
    }
  }
  for (const ResidualBlock& r : residuals_) {
    if (r.landmark < 0) continue;
    const Landmark& lm = landmarks_[r.landmark];
    for (int slot = r.first_slot; slot < r.first_slot + r.num_blocks; ++slot) {
      const Block& b = blocks_[slot_block_[slot]];
      if (b.constant || b.eliminated) continue;
      const auto found = std::find_if(
          lm.blocks.begin(), lm.blocks.end(),
          [&b](const normal_equations::CouplingBlock& c) { return c.offset == b.offset; });
      slot_coupling_offset_[slot] = lm.coupling_offset + found->row_offset;
    }
  }
  for (Linearization& lin : linearizations_) {
    lin.residuals.assign(residual_size, 0.0);
    lin.jacobians.assign(jacobian_size, 0.0);
    lin.plus_jacobians.assign(plus_size, 0.0);
    lin.plus_is_selection.assign(blocks_.size(), 0);
  }
  ambient_jacobian_buffer_.assign(ambient_size, 0.0);
  jacobian_pointers_.assign(max_blocks, nullptr);
  coupling_buffer_.assign(coupling_size, 0.0);
  H_cc_.setZero(camera_size_, camera_size_);
  g_c_.setZero(camera_size_);
  H_ll_.setZero(num_landmarks_);
  g_l_.setZero(num_landmarks_);
  prepared_ = true;
}

void SchurDoglegSolver::updatePlusJacobians(bool at_candidate, Linearization* lin) const {
  for (size_t index = 0; index < blocks_.size(); ++index) {
    const Block& b = blocks_[index];
    if (b.plus_jacobian_offset < 0) continue;
    const double* x = at_candidate ? candidate_state_.data() + b.state_offset : b.x;
    double* P = lin->plus_jacobians.data() + b.plus_jacobian_offset;
    b.manifold->PlusJacobian(x, P);
    // The pose manifold's [I; 0] (and any like it) needs no multiplication.
    bool selection = true;
    for (int i = 0; i < b.size && selection; ++i) {
      for (int j = 0; j < b.tangent_size; ++j) {
        if (P[i * b.tangent_size + j] != (i == j ? 1.0 : 0.0)) {
          selection = false;
          break;
        }
      }
    }
    lin->plus_is_selection[index] = selection;
  }
}

bool SchurDoglegSolver::evaluate(bool at_candidate, Linearization* lin, double* cost) {
  const std::vector<const double*>& pointers =
      at_candidate ? candidate_pointers_ : current_pointers_;
  updatePlusJacobians(at_candidate, lin);
  double total = 0.0;
  for (const ResidualBlock& rb : residuals_) {
    const int m = rb.num_residuals;
    double* residual = lin->residuals.data() + rb.residual_offset;
    double** jacobians = jacobian_pointers_.data();
    double* ambient = ambient_jacobian_buffer_.data();
    for (int k = 0; k < rb.num_blocks; ++k) {
      const int slot = rb.first_slot + k;
      jacobians[k] = nullptr;
      if (slot_jacobian_offset_[slot] < 0) continue;
      const Block& b = blocks_[slot_block_[slot]];
      if (!b.manifold) {
        // Ambient and tangent Jacobian are the same: written in place.
        jacobians[k] = lin->jacobians.data() + slot_jacobian_offset_[slot];
        continue;
      }
      jacobians[k] = ambient;
      ambient += m * b.size;
    }
    if (!rb.cost->Evaluate(pointers.data() + rb.first_slot, residual, jacobians)) return false;
    Eigen::Map<Eigen::VectorXd> r(residual, m);
    // Non-finite values are caught once, below: they propagate into the cost and the buffers.
    const double squared_norm = r.squaredNorm();
    double rho[3] = {squared_norm, 1.0, 0.0};
    if (rb.loss) rb.loss->Evaluate(squared_norm, rho);
    total += 0.5 * rho[0];

    // Tangent Jacobians of the manifold blocks: ambient Jacobian times the plus-Jacobian.
    for (int k = 0; k < rb.num_blocks; ++k) {
      const int slot = rb.first_slot + k;
      if (slot_jacobian_offset_[slot] < 0) continue;
      const int index = slot_block_[slot];
      const Block& b = blocks_[index];
      if (!b.manifold) continue;
      double* tangent = lin->jacobians.data() + slot_jacobian_offset_[slot];
      if (lin->plus_is_selection[index]) {
        // The leading columns of each row (plain copies: the blocks are tiny).
        for (int row = 0; row < m; ++row) {
          std::copy_n(jacobians[k] + row * b.size, b.tangent_size,
                      tangent + row * b.tangent_size);
        }
      } else {
        RowMap(tangent, m, b.tangent_size).noalias() =
            ConstRowMap(jacobians[k], m, b.size) *
            ConstRowMap(lin->plus_jacobians.data() + b.plus_jacobian_offset, b.size,
                        b.tangent_size);
      }
    }
    if (!rb.loss) continue;
    const normal_equations::RobustCorrection correction(rho, squared_norm);
    if (correction.isIdentity()) continue;
    for (int k = 0; k < rb.num_blocks; ++k) {
      const int slot = rb.first_slot + k;
      if (slot_jacobian_offset_[slot] < 0) continue;
      correction.correctJacobian(r, lin->jacobians.data() + slot_jacobian_offset_[slot],
                                 blocks_[slot_block_[slot]].tangent_size);
    }
    correction.correctResidual(r);
  }
  // One contiguous pass each; checking every small row-major block on its own cost more.
  if (!std::isfinite(total) ||
      !Eigen::Map<const Eigen::VectorXd>(lin->residuals.data(), lin->residuals.size()).allFinite() ||
      !Eigen::Map<const Eigen::VectorXd>(lin->jacobians.data(), lin->jacobians.size()).allFinite()) {
    return false;
  }
  *cost = total;
  return true;
}

double SchurDoglegSolver::buildNormalEquations() {
  normal_equations_current_ = true;
  const Linearization& lin = linearizations_[current_];
  H_cc_.setZero();
  g_c_.setZero();
  H_ll_.setZero();
  g_l_.setZero();
  std::fill(coupling_buffer_.begin(), coupling_buffer_.end(), 0.0);
  for (const ResidualBlock& rb : residuals_) {
    const int m = rb.num_residuals;
    const double* r = lin.residuals.data() + rb.residual_offset;
    const double* J_landmark = nullptr;
    if (rb.landmark >= 0) {
      J_landmark = lin.jacobians.data() + slot_jacobian_offset_[rb.landmark_slot];
      double hll = 0.0, gl = 0.0;
      for (int k = 0; k < m; ++k) {
        hll += J_landmark[k] * J_landmark[k];
        gl += J_landmark[k] * r[k];
      }
      H_ll_(rb.landmark) += hll;
      g_l_(rb.landmark) += gl;
    }
    camera_jacobians_.clear();
    for (int slot = rb.first_slot; slot < rb.first_slot + rb.num_blocks; ++slot) {
      if (slot_jacobian_offset_[slot] < 0 || slot == rb.landmark_slot) continue;
      const Block& block = blocks_[slot_block_[slot]];
      const double* J = lin.jacobians.data() + slot_jacobian_offset_[slot];
      camera_jacobians_.push_back({J, block.tangent_size, block.offset});
      if (J_landmark) {
        normal_equations::addTransposedProduct(J, block.tangent_size, J_landmark, 1, m,
                                               coupling_buffer_.data() +
                                                   slot_coupling_offset_[slot],
                                               block.tangent_size);
      }
    }
    if (rb.hessian_provider && rb.landmark < 0) {
      addProvidedHessian(rb);
      normal_equations::addGradient(camera_jacobians_, m, r, g_c_.data());
    } else {
      accumulator_.add(camera_jacobians_, m, r, H_cc_.data(), camera_size_, g_c_.data());
    }
  }
  normal_equations::mirrorUpperTriangle(H_cc_);

  scale_c_ = (Eigen::VectorXd::Ones(camera_size_) + H_cc_.diagonal().cwiseSqrt());
  scale_l_ = (Eigen::VectorXd::Ones(num_landmarks_) + H_ll_.cwiseSqrt());
  const double max_c = camera_size_ > 0 ? g_c_.cwiseAbs().maxCoeff() : 0.0;
  const double max_l = num_landmarks_ > 0 ? g_l_.cwiseAbs().maxCoeff() : 0.0;
  return std::max(max_c, max_l);
}

void SchurDoglegSolver::addProvidedHessian(const ResidualBlock& rb) {
  rb.hessian_provider->gaussNewtonHessian(current_pointers_.data() + rb.first_slot,
                                          &provided_hessian_);
  // Upper triangle of H_cc, as the other residuals; the provider's layout is all blocks' tangent
  // columns in parameter order.
  int column_a = 0;
  for (int a = rb.first_slot; a < rb.first_slot + rb.num_blocks; ++a) {
    const Block& ba = blocks_[slot_block_[a]];
    int column_b = 0;
    for (int b = rb.first_slot; b < rb.first_slot + rb.num_blocks; ++b) {
      const Block& bb = blocks_[slot_block_[b]];
      if (slot_jacobian_offset_[a] >= 0 && slot_jacobian_offset_[b] >= 0 &&
          ba.offset <= bb.offset) {
        H_cc_.block(ba.offset, bb.offset, ba.tangent_size, bb.tangent_size) +=
            provided_hessian_.block(column_a, column_b, ba.tangent_size, bb.tangent_size);
      }
      column_b += bb.tangent_size;
    }
    column_a += ba.tangent_size;
  }
}

bool SchurDoglegSolver::factorizeReducedSystem(double mu, const SchurDoglegOptions& options,
                                               const std::vector<TangentInformation>& added) {
  // [H_cc + mu D_c, W; W^T, H_ll + mu D_l] [dc; dl] = -[g_c; g_l]; the inverse depths are
  // eliminated: (H_cc + mu D_c - W diag(d)^-1 W^T) dc = -g_c + W diag(d)^-1 g_l.
  reduced_ = H_cc_;
  for (int i = 0; i < camera_size_; ++i) {
    reduced_(i, i) += mu * clampDiagonal(H_cc_(i, i), options);
  }
  reduced_rhs_ = -g_c_;
  landmark_inverse_.resize(num_landmarks_);
  const int ld = camera_size_;
  for (int l = 0; l < num_landmarks_; ++l) {
    const double inverse = 1.0 / (H_ll_(l) + mu * clampDiagonal(H_ll_(l), options));
    if (!std::isfinite(inverse)) return false;
    landmark_inverse_(l) = inverse;
    const Landmark& lm = landmarks_[l];
    const double* w = coupling_buffer_.data() + lm.coupling_offset;
    const double rhs_weight = g_l_(l) * inverse;
    for (const normal_equations::CouplingBlock& block : lm.blocks) {
      const double* wa = w + block.row_offset;
      for (int i = 0; i < block.size; ++i) reduced_rhs_(block.offset + i) += rhs_weight * wa[i];
    }
    normal_equations::subtractScaledOuterProduct(w, lm.blocks, inverse, reduced_.data(), ld);
  }
  for (const TangentInformation& info : added) {
    const Block& b = blocks_[index_.at(info.block)];
    reduced_.block(b.offset, b.offset, b.tangent_size, b.tangent_size) += info.information;
  }
  // Factorized in place (upper factor U, reduced = U^T U): reduced_ is rebuilt for every solve.
  // The own kernel, not Eigen's LLT: the same factor, twice as fast with AVX2 + FMA.
  return dense_cholesky::factorizeUpper(reduced_.data(), camera_size_,
                                        static_cast<int>(reduced_.rows()));
}

bool SchurDoglegSolver::solveGaussNewton(double mu, const SchurDoglegOptions& options) {
  if (!factorizeReducedSystem(mu, options)) return false;
  // U^T U dc = rhs, as Eigen's LLT solves it.
  gauss_newton_c_ = reduced_rhs_;
  reduced_.transpose().triangularView<Eigen::Lower>().solveInPlace(gauss_newton_c_);
  reduced_.triangularView<Eigen::Upper>().solveInPlace(gauss_newton_c_);
  if (!gauss_newton_c_.allFinite()) return false;
  gauss_newton_l_.resize(num_landmarks_);
  for (int l = 0; l < num_landmarks_; ++l) {
    gauss_newton_l_(l) = -(g_l_(l) + couplingTimes(l, gauss_newton_c_)) * landmark_inverse_(l);
  }
  return gauss_newton_l_.allFinite();
}

double SchurDoglegSolver::couplingTimes(int l, const Eigen::VectorXd& v_c) const {
  const Landmark& lm = landmarks_[l];
  const double* w = coupling_buffer_.data() + lm.coupling_offset;
  double sum = 0.0;
  for (const normal_equations::CouplingBlock& block : lm.blocks) {
    const double* wa = w + block.row_offset;
    for (int i = 0; i < block.size; ++i) sum += wa[i] * v_c(block.offset + i);
  }
  return sum;
}

void SchurDoglegSolver::multiplyHessian(const Eigen::VectorXd& v_c, const Eigen::VectorXd& v_l,
                                        Eigen::VectorXd* out_c, Eigen::VectorXd* out_l) const {
  out_c->noalias() = H_cc_ * v_c;
  *out_l = H_ll_.cwiseProduct(v_l);
  for (int l = 0; l < num_landmarks_; ++l) {
    (*out_l)(l) += couplingTimes(l, v_c);
    // out_c += W_l v_l
    const Landmark& lm = landmarks_[l];
    const double* w = coupling_buffer_.data() + lm.coupling_offset;
    for (const normal_equations::CouplingBlock& block : lm.blocks) {
      Eigen::Map<const Eigen::VectorXd> wa(w + block.row_offset, block.size);
      out_c->segment(block.offset, block.size) += v_l(l) * wa;
    }
  }
}

double SchurDoglegSolver::scaledNorm(const Eigen::VectorXd& v_c, const Eigen::VectorXd& v_l) const {
  return std::sqrt(v_c.cwiseProduct(scale_c_).squaredNorm() +
                   v_l.cwiseProduct(scale_l_).squaredNorm());
}

void SchurDoglegSolver::computeCauchyStep() {
  // The model's minimum along the scaled steepest descent -g / scale^2.
  const Eigen::VectorXd p_c = g_c_.cwiseQuotient(scale_c_.cwiseAbs2());
  const Eigen::VectorXd p_l = g_l_.cwiseQuotient(scale_l_.cwiseAbs2());
  multiplyHessian(p_c, p_l, &product_c_, &product_l_);
  const double curvature = p_c.dot(product_c_) + p_l.dot(product_l_);
  const double alpha = curvature > 0.0 ? (g_c_.dot(p_c) + g_l_.dot(p_l)) / curvature : 0.0;
  cauchy_c_ = -alpha * p_c;
  cauchy_l_ = -alpha * p_l;
  have_cauchy_step_ = true;
}

bool SchurDoglegSolver::doglegStep(double radius) {
  const double gauss_newton_norm = scaledNorm(gauss_newton_c_, gauss_newton_l_);
  if (gauss_newton_norm <= radius) {
    step_c_ = gauss_newton_c_;
    step_l_ = gauss_newton_l_;
    return true;
  }
  // Needed only when the Gauss-Newton step leaves the trust region (rarely: then computed once
  // per linearization).
  if (!have_cauchy_step_) computeCauchyStep();
  const double cauchy_norm = scaledNorm(cauchy_c_, cauchy_l_);
  if (cauchy_norm >= radius) {
    step_c_ = (radius / cauchy_norm) * cauchy_c_;
    step_l_ = (radius / cauchy_norm) * cauchy_l_;
    return false;
  }
  // The point of the segment Cauchy -> Gauss-Newton on the trust region's boundary.
  const Eigen::VectorXd d_c = (gauss_newton_c_ - cauchy_c_).cwiseProduct(scale_c_);
  const Eigen::VectorXd d_l = (gauss_newton_l_ - cauchy_l_).cwiseProduct(scale_l_);
  const Eigen::VectorXd s_c = cauchy_c_.cwiseProduct(scale_c_);
  const Eigen::VectorXd s_l = cauchy_l_.cwiseProduct(scale_l_);
  const double a = d_c.squaredNorm() + d_l.squaredNorm();
  const double b = 2.0 * (s_c.dot(d_c) + s_l.dot(d_l));
  const double c = cauchy_norm * cauchy_norm - radius * radius;
  const double beta =
      a > 0.0 ? (-b + std::sqrt(std::max(0.0, b * b - 4.0 * a * c))) / (2.0 * a) : 0.0;
  step_c_ = cauchy_c_ + beta * (gauss_newton_c_ - cauchy_c_);
  step_l_ = cauchy_l_ + beta * (gauss_newton_l_ - cauchy_l_);
  return false;
}

void SchurDoglegSolver::writeCandidate() {
  for (const Block& b : blocks_) {
    double* out = candidate_state_.data() + b.state_offset;
    if (b.constant) {
      std::copy(b.x, b.x + b.size, out);
    } else if (b.eliminated) {
      out[0] = b.x[0] + step_l_(b.offset);
    } else if (b.manifold) {
      b.manifold->Plus(b.x, step_c_.data() + b.offset, out);
    } else {
      for (int k = 0; k < b.size; ++k) out[k] = b.x[k] + step_c_(b.offset + k);
    }
  }
}

void SchurDoglegSolver::acceptCandidate() {
  for (const Block& b : blocks_) {
    if (b.constant) continue;
    const double* in = candidate_state_.data() + b.state_offset;
    std::copy(in, in + b.size, b.x);
  }
}

SchurDoglegSummary SchurDoglegSolver::solve(const SchurDoglegOptions& options) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = Clock::now();
  SchurDoglegSummary summary;
  if (!prepared_) prepare();
  has_solution_linearization_ = false;
  normal_equations_current_ = false;

  current_ = 0;
  double cost = 0.0;
  if (!evaluate(false, &linearizations_[current_], &cost)) {
    summary.message = "the initial state does not evaluate (cost function failed or non-finite)";
    return withFailure(std::move(summary));
  }
  summary.usable = true;
  has_solution_linearization_ = true;  // current_ follows every accepted step
  summary.initial_cost = summary.final_cost = cost;
  if (camera_size_ + num_landmarks_ == 0) {
    summary.message = "no free parameter";
    return withFailure(std::move(summary));
  }
  if (buildNormalEquations() <= options.gradient_tolerance) {
    summary.message = "gradient tolerance reached";
    return withFailure(std::move(summary));
  }

  double radius = options.initial_trust_radius;
  double mu = options.min_mu;
  bool have_steps = false;  // the Gauss-Newton step of the current linearization
  while (summary.iterations < options.max_iterations) {
    if (options.max_solver_time > 0.0 &&
        std::chrono::duration<double>(Clock::now() - start).count() >= options.max_solver_time) {
      summary.message = "time limit reached";
      break;
    }
    ++summary.iterations;
    if (!have_steps) {
      bool solved = false;
      for (; mu <= options.max_mu; mu *= 10.0) {
        if ((solved = solveGaussNewton(mu, options))) break;
      }
      if (!solved) {
        summary.message = "the linearized system is singular";
        summary.linear_solver_failed = true;
        mu = options.min_mu;
        break;
      }
      have_steps = true;
      have_cauchy_step_ = false;
    }
    const bool full_gauss_newton_step = doglegStep(radius);

    double state_norm = 0.0;
    for (const Block& b : blocks_) {
      if (!b.constant) state_norm += Eigen::Map<const Eigen::VectorXd>(b.x, b.size).squaredNorm();
    }
    const double step_norm = std::sqrt(step_c_.squaredNorm() + step_l_.squaredNorm());
    if (step_norm <= options.parameter_tolerance *
                         (std::sqrt(state_norm) + options.parameter_tolerance)) {
      summary.message = "parameter tolerance reached";
      break;
    }
    // Decrease predicted by the quadratic model: -(g.d + d^T H d / 2).
    multiplyHessian(step_c_, step_l_, &product_c_, &product_l_);
    const double model_decrease = -(g_c_.dot(step_c_) + g_l_.dot(step_l_)) -
                                  0.5 * (step_c_.dot(product_c_) + step_l_.dot(product_l_));
    // Only the full step measures the distance to the optimum; a truncated one says nothing.
    if (full_gauss_newton_step && model_decrease < options.min_model_decrease) {
      --summary.iterations;  // no step tried
      summary.message = "converged: the Gauss-Newton step predicts a negligible decrease";
      break;
    }
    writeCandidate();
    // Evaluated with its Jacobians: nearly every step is accepted, and this is then the next
    // linearization (one pass over the residuals instead of two).
    Linearization* trial = &linearizations_[1 - current_];
    double new_cost = 0.0;
    double gain_ratio = -1.0;
    if (model_decrease > 0.0 && evaluate(true, trial, &new_cost)) {
      gain_ratio = (cost - new_cost) / model_decrease;
    }
    if (gain_ratio <= options.min_relative_decrease) {
      radius *= 0.5;  // rejected: a smaller region, the same Gauss-Newton step
      if (radius < options.min_trust_radius) {
        summary.message = "trust region radius below its minimum";
        break;
      }
      continue;
    }

    const double step_scaled_norm = scaledNorm(step_c_, step_l_);
    if (gain_ratio > 0.75) {
      radius = std::min(options.max_trust_radius, std::max(radius, 3.0 * step_scaled_norm));
    } else if (gain_ratio < 0.25) {
      radius *= 0.5;
    }
    mu = std::max(options.min_mu, mu / 5.0);
    acceptCandidate();
    current_ = 1 - current_;
    normal_equations_current_ = false;
    ++summary.successful_steps;
    const double cost_change = cost - new_cost;
    cost = new_cost;
    summary.final_cost = cost;
    if (std::abs(cost_change) <= options.function_tolerance * cost) {
      summary.message = "function tolerance reached";
      break;
    }
    have_steps = false;
    if (buildNormalEquations() <= options.gradient_tolerance) {
      summary.message = "gradient tolerance reached";
      break;
    }
  }
  if (summary.message.empty()) summary.message = "iteration limit reached";
  return withFailure(std::move(summary));
}

bool SchurDoglegSolver::marginalCovariance(const std::vector<const double*>& blocks,
                                           Eigen::MatrixXd* covariance,
                                           const std::vector<TangentInformation>& added) {
  if (!has_solution_linearization_ || camera_size_ == 0) return false;
  const auto is_free = [&](const double* x) {
    const auto it = index_.find(x);
    return it != index_.end() && !blocks_[it->second].eliminated && !blocks_[it->second].constant;
  };
  int size = 0;
  for (const double* x : blocks) {
    if (!is_free(x)) return false;
    size += blocks_[index_.at(x)].tangent_size;
  }
  for (const TangentInformation& info : added) {
    if (!is_free(info.block)) return false;
    const int n = blocks_[index_.at(info.block)].tangent_size;
    if (info.information.rows() != n || info.information.cols() != n) return false;
  }
  // At the solution's own linearization and without the solver's damping: mu D is tiny next to
  // the largest curvatures, but not next to the weakest (the nearly unobservable directions,
  // whose variance is the point here).
  if (!normal_equations_current_) buildNormalEquations();
  if (!factorizeReducedSystem(0.0, SchurDoglegOptions(), added)) return false;
  // S = U^T U is the information of the camera side with the landmarks eliminated (the Schur
  // complement is exactly their marginalization), so the wanted block of S^-1 is
  // E^T U^-1 U^-T E = X^T X with U^T X = E, E selecting the blocks' columns.
  Eigen::MatrixXd selection = Eigen::MatrixXd::Zero(camera_size_, size);
  int column = 0;
  for (const double* x : blocks) {
    const Block& b = blocks_[index_.at(x)];
    for (int k = 0; k < b.tangent_size; ++k) selection(b.offset + k, column++) = 1.0;
  }
  reduced_.transpose().triangularView<Eigen::Lower>().solveInPlace(selection);
  *covariance = selection.transpose() * selection;
  return covariance->allFinite();
}

}  // namespace vins_estimator
