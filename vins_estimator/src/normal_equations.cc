#include "vins_estimator/normal_equations.h"

#include <algorithm>
#include <cmath>

#include "vins_estimator/simd.h"

namespace vins_estimator {
namespace normal_equations {

namespace {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Residuals with more rows than this (the marginalization prior) go through one dense product.
constexpr int kDenseResidualRows = 16;

using simd::load;
using simd::store;
using simd::Vec2;
using simd::Vec4;

// Read once: the kernels are called millions of times per bag.
const bool kUseAvx2Fma = simd::hasAvx2Fma();

// The visual factors' 2 x 6 blocks, compiled twice (simd.h): one 4-wide and one 2-wide vector
// per column of H, two fused multiply-adds each in the AVX2 build.
// H (6 x nb) += A^T B for row-major A (2 x 6) and B (2 x nb).
template <int NB>
VINS_SIMD_INLINE void addTransposedProduct2x6(const double* A, const double* B, double* H, int ld) {
  Vec4 a0_lo, a1_lo;
  Vec2 a0_hi, a1_hi;
  load(a0_lo, A);
  load(a0_hi, A + 4);
  load(a1_lo, A + 6);
  load(a1_hi, A + 10);
  for (int j = 0; j < NB; ++j) {
    double* column = H + j * ld;
    const double b0 = B[j], b1 = B[NB + j];
    Vec4 lo;
    Vec2 hi;
    load(lo, column);
    load(hi, column + 4);
    lo += a0_lo * b0;
    lo += a1_lo * b1;
    hi += a0_hi * b0;
    hi += a1_hi * b1;
    store(column, lo);
    store(column + 4, hi);
  }
}

VINS_SIMD_AVX2_FMA void add2x6x6Avx2Fma(const double* A, const double* B, double* H, int ld) {
  addTransposedProduct2x6<6>(A, B, H, ld);
}
VINS_SIMD_AVX2_FMA void add2x6x1Avx2Fma(const double* A, const double* B, double* H, int ld) {
  addTransposedProduct2x6<1>(A, B, H, ld);
}
void add2x6x6Baseline(const double* A, const double* B, double* H, int ld) {
  addTransposedProduct2x6<6>(A, B, H, ld);
}
void add2x6x1Baseline(const double* A, const double* B, double* H, int ld) {
  addTransposedProduct2x6<1>(A, B, H, ld);
}

// Every other shape (the time offset's column, the IMU factor's 15 rows), baseline only.
void addTransposedProductGeneric(const double* A, int na, const double* B, int nb, int m,
                                 double* H, int ld) {
  if (m == 2 && na == 1) {
    // The time offset's single column against a pose, itself and the inverse depth: one row
    // of H, its entries a column stride apart.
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

using Kernel2x6 = void (*)(const double* A, const double* B, double* H, int ld);

// The shape switch of addTransposedProduct, with the 2 x 6 kernels of one build.
template <Kernel2x6 kernel2x6x6, Kernel2x6 kernel2x6x1>
VINS_SIMD_INLINE void addTransposedProductWith(const double* A, int na, const double* B, int nb,
                                               int m, double* H, int ld) {
  if (m == 2 && na == 6 && nb == 6) return kernel2x6x6(A, B, H, ld);
  if (m == 2 && na == 6 && nb == 1) return kernel2x6x1(A, B, H, ld);
  addTransposedProductGeneric(A, na, B, nb, m, H, ld);
}

VINS_SIMD_INLINE void subtractScaledOuterProductImpl(const double* w,
                                                     const std::vector<CouplingBlock>& blocks,
                                                     double s, double* H, int ld) {
  for (size_t a = 0; a < blocks.size(); ++a) {
    const CouplingBlock& row = blocks[a];
    const double* wa = w + row.row_offset;
    double* H_row = H + row.offset;
    if (row.size == 6) {
      // A pose's six rows: each column of H as one 4-wide and one 2-wide vector.
      Vec4 scaled_lo;
      Vec2 scaled_hi;
      load(scaled_lo, wa);
      load(scaled_hi, wa + 4);
      scaled_lo *= s;
      scaled_hi *= s;
      for (size_t b = a; b < blocks.size(); ++b) {
        const double* wb = w + blocks[b].row_offset;
        double* column = H_row + blocks[b].offset * ld;
        for (int j = 0; j < blocks[b].size; ++j, column += ld) {
          Vec4 lo;
          Vec2 hi;
          load(lo, column);
          load(hi, column + 4);
          lo -= scaled_lo * wb[j];
          hi -= scaled_hi * wb[j];
          store(column, lo);
          store(column + 4, hi);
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

VINS_SIMD_AVX2_FMA void subtractScaledOuterProductAvx2FmaImpl(
    const double* w, const std::vector<CouplingBlock>& blocks, double s, double* H, int ld) {
  subtractScaledOuterProductImpl(w, blocks, s, H, ld);
}

void subtractScaledOuterProductBaselineImpl(const double* w,
                                            const std::vector<CouplingBlock>& blocks, double s,
                                            double* H, int ld) {
  subtractScaledOuterProductImpl(w, blocks, s, H, ld);
}

}  // namespace

void addTransposedProductAvx2Fma(const double* A, int na, const double* B, int nb, int m,
                                 double* H, int ld) {
  addTransposedProductWith<add2x6x6Avx2Fma, add2x6x1Avx2Fma>(A, na, B, nb, m, H, ld);
}

void addTransposedProductBaseline(const double* A, int na, const double* B, int nb, int m,
                                  double* H, int ld) {
  addTransposedProductWith<add2x6x6Baseline, add2x6x1Baseline>(A, na, B, nb, m, H, ld);
}

void subtractScaledOuterProductAvx2Fma(const double* w, const std::vector<CouplingBlock>& blocks,
                                       double s, double* H, int ld) {
  subtractScaledOuterProductAvx2FmaImpl(w, blocks, s, H, ld);
}

void subtractScaledOuterProductBaseline(const double* w, const std::vector<CouplingBlock>& blocks,
                                        double s, double* H, int ld) {
  subtractScaledOuterProductBaselineImpl(w, blocks, s, H, ld);
}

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
  // The switch inlined here, not a call of the exported variants: those would go through the
  // PLT on every one of the millions of calls.
  if (kUseAvx2Fma) {
    return addTransposedProductWith<add2x6x6Avx2Fma, add2x6x1Avx2Fma>(A, na, B, nb, m, H, ld);
  }
  addTransposedProductWith<add2x6x6Baseline, add2x6x1Baseline>(A, na, B, nb, m, H, ld);
}

void subtractScaledOuterProduct(const double* w, const std::vector<CouplingBlock>& blocks,
                                double s, double* H, int ld) {
  if (kUseAvx2Fma) return subtractScaledOuterProductAvx2FmaImpl(w, blocks, s, H, ld);
  subtractScaledOuterProductBaselineImpl(w, blocks, s, H, ld);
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
