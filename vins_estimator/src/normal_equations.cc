#include "vins_estimator/normal_equations.h"

#include <algorithm>
#include <cmath>

namespace vins_estimator {
namespace normal_equations {

namespace {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Residuals with more rows than this (the marginalization prior) go through one dense product.
constexpr int kDenseResidualRows = 16;

// Fixed-size A^T B for the visual factors' blocks, where Eigen's dynamic-size products spend
// more time dispatching than multiplying.
template <int M, int NA, int NB>
void addTransposedProductFixed(const double* A, const double* B, double* H, int ld) {
  // Row-major M x N (a single column is stored the same either way; Eigen wants it ColMajor).
  using MatA = Eigen::Matrix<double, M, NA, NA == 1 ? Eigen::ColMajor : Eigen::RowMajor>;
  using MatB = Eigen::Matrix<double, M, NB, NB == 1 ? Eigen::ColMajor : Eigen::RowMajor>;
  Eigen::Map<Eigen::Matrix<double, NA, NB>, 0, Eigen::OuterStride<>> block(H, NA, NB,
                                                                          Eigen::OuterStride<>(ld));
  // Local copies: the compiler then knows the stores into H do not change A and B, and keeps
  // them in registers instead of reloading them for every two entries of H.
  const MatA a = Eigen::Map<const MatA>(A);
  const MatB b = Eigen::Map<const MatB>(B);
  block.noalias() += a.transpose().lazyProduct(b);
}

}  // namespace

RobustCorrection::RobustCorrection(const double rho[3], double squared_norm) {
  sqrt_rho1_ = std::sqrt(std::max(rho[1], 0.0));
  residual_scaling_ = sqrt_rho1_;
  if (squared_norm > 0.0 && rho[2] > 0.0 && rho[1] > 0.0) {
    const double alpha = 1.0 - std::sqrt(1.0 + 2.0 * squared_norm * rho[2] / rho[1]);
    residual_scaling_ = sqrt_rho1_ / (1.0 - alpha);
    alpha_sq_norm_ = alpha / squared_norm;
  }
}

void RobustCorrection::correctJacobian(const Eigen::Ref<const Eigen::VectorXd>& r, double* J,
                                       int cols) const {
  if (alpha_sq_norm_ != 0.0) {
    Eigen::Map<RowMatrix> jacobian(J, r.size(), cols);
    const Eigen::RowVectorXd rT_J = r.transpose() * jacobian;
    jacobian -= alpha_sq_norm_ * r * rT_J;
  }
  // A plain loop: the block is small, Eigen's dynamic-size expression costs more than the work.
  const int size = static_cast<int>(r.size()) * cols;
  for (int k = 0; k < size; ++k) J[k] *= sqrt_rho1_;
}

void addTransposedProduct(const double* A, int na, const double* B, int nb, int m, double* H,
                          int ld) {
  if (m == 2 && na == 6 && nb == 6) return addTransposedProductFixed<2, 6, 6>(A, B, H, ld);
  if (m == 2 && na == 6 && nb == 1) return addTransposedProductFixed<2, 6, 1>(A, B, H, ld);
  // The time offset's one column against a pose, itself and the inverse depth.
  if (m == 2 && na == 1) {
    // A single column: one row of H, its entries a column stride apart.
    const double a0 = A[0], a1 = A[1];
    for (int j = 0; j < nb; ++j) H[j * ld] += a0 * B[j] + a1 * B[nb + j];
    return;
  }
  for (int k = 0; k < m; ++k) {
    const double* a = A + k * na;
    const double* b = B + k * nb;
    for (int j = 0; j < nb; ++j) {
      const double bj = b[j];
      double* column = H + j * ld;
      for (int i = 0; i < na; ++i) column[i] += a[i] * bj;
    }
  }
}

void subtractScaledOuterProduct(const double* w, const std::vector<CouplingBlock>& blocks,
                                double s, double* H, int ld) {
  using Vector6 = Eigen::Matrix<double, 6, 1>;
  for (size_t a = 0; a < blocks.size(); ++a) {
    const CouplingBlock& row = blocks[a];
    const double* wa = w + row.row_offset;
    double* H_row = H + row.offset;
    if (row.size == 6) {
      // A pose's six rows: whole columns as fixed-size vectors.
      const Vector6 scaled = s * Eigen::Map<const Vector6>(wa);
      for (size_t b = a; b < blocks.size(); ++b) {
        const double* wb = w + blocks[b].row_offset;
        double* column = H_row + blocks[b].offset * ld;
        if (blocks[b].size == 6) {  // pose x pose, the bulk: a loop of fixed length
          for (int j = 0; j < 6; ++j) Eigen::Map<Vector6>(column + j * ld) -= scaled * wb[j];
          continue;
        }
        for (int j = 0; j < blocks[b].size; ++j, column += ld) {
          Eigen::Map<Vector6>(column) -= scaled * wb[j];
        }
      }
      continue;
    }
    for (size_t b = a; b < blocks.size(); ++b) {
      const double* wb = w + blocks[b].row_offset;
      double* column = H_row + blocks[b].offset * ld;
      for (int j = 0; j < blocks[b].size; ++j, column += ld) {
        for (int i = 0; i < row.size; ++i) column[i] -= (s * wa[i]) * wb[j];
      }
    }
  }
}

void addGradient(const std::vector<JacobianBlock>& blocks, int rows, const double* r, double* g) {
  for (const JacobianBlock& a : blocks) {
    addTransposedProduct(a.jacobian, a.tangent_size, r, 1, rows, g + a.offset, a.tangent_size);
  }
}

void Accumulator::add(const std::vector<JacobianBlock>& blocks, int rows, const double* r,
                      double* H, int ld, double* g) {
  addGradient(blocks, rows, r, g);
  if (rows > kDenseResidualRows) {
    // J^T J of all blocks at once (one symmetric rank update), then scattered.
    int columns = 0;
    for (const JacobianBlock& a : blocks) columns += a.tangent_size;
    dense_jacobian_.resize(rows, columns);
    int column = 0;
    for (const JacobianBlock& a : blocks) {
      dense_jacobian_.middleCols(column, a.tangent_size) =
          Eigen::Map<const RowMatrix>(a.jacobian, rows, a.tangent_size);
      column += a.tangent_size;
    }
    dense_product_.setZero(columns, columns);
    dense_product_.selfadjointView<Eigen::Upper>().rankUpdate(dense_jacobian_.transpose());
    Eigen::Map<Eigen::MatrixXd, 0, Eigen::OuterStride<>> Hmap(H, ld, ld, Eigen::OuterStride<>(ld));
    int column_a = 0;
    for (size_t ia = 0; ia < blocks.size(); ++ia) {
      const JacobianBlock& a = blocks[ia];
      int column_b = column_a;
      for (size_t ib = ia; ib < blocks.size(); ++ib) {
        const JacobianBlock& b = blocks[ib];
        const auto product =
            dense_product_.block(column_a, column_b, a.tangent_size, b.tangent_size);
        if (ia == ib) {
          Hmap.block(a.offset, a.offset, a.tangent_size, a.tangent_size)
              .triangularView<Eigen::Upper>() += product;
        } else if (a.offset <= b.offset) {
          Hmap.block(a.offset, b.offset, a.tangent_size, b.tangent_size) += product;
        } else {
          Hmap.block(b.offset, a.offset, b.tangent_size, a.tangent_size) += product.transpose();
        }
        column_b += b.tangent_size;
      }
      column_a += a.tangent_size;
    }
    return;
  }
  for (size_t ia = 0; ia < blocks.size(); ++ia) {
    const JacobianBlock& a = blocks[ia];
    for (size_t ib = ia; ib < blocks.size(); ++ib) {
      const JacobianBlock& b = blocks[ib];
      // Upper triangle: the block whose columns come first is transposed.
      if (a.offset <= b.offset) {
        addTransposedProduct(a.jacobian, a.tangent_size, b.jacobian, b.tangent_size, rows,
                             H + a.offset + b.offset * ld, ld);
      } else {
        addTransposedProduct(b.jacobian, b.tangent_size, a.jacobian, a.tangent_size, rows,
                             H + b.offset + a.offset * ld, ld);
      }
    }
  }
}

void mirrorUpperTriangle(Eigen::MatrixXd& H) {
  H.triangularView<Eigen::StrictlyLower>() = H.transpose();
}

}  // namespace normal_equations
}  // namespace vins_estimator
