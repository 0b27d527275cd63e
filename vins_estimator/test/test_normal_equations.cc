// The normal-equation kernels against plain Eigen products: every shape of addTransposedProduct
// (the fixed-size paths of the visual factors, the time offset's single column, the generic
// loop) writes A^T B into its block of a larger column-major H and nothing else; Accumulator::add
// gives the upper triangle of J^T J and J^T r for short and tall residuals; the Schur complement's
// scaled outer products land in their block; the robust-loss correction gives the loss's gradient
// and Gauss-Newton Hessian.
#include "vins_estimator/normal_equations.h"
#include "vins_estimator/simd.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>
#include <vector>

namespace vins_estimator {
namespace {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Each kernel as dispatched, and both of its builds (the AVX2 + FMA one where this CPU runs it).
template <typename Fn>
std::vector<std::pair<const char*, Fn*>> variants(Fn* dispatched, Fn* avx2_fma, Fn* baseline) {
  std::vector<std::pair<const char*, Fn*>> out{{"dispatched", dispatched}, {"baseline", baseline}};
  if (simd::hasAvx2Fma()) out.push_back({"avx2_fma", avx2_fma});
  return out;
}

TEST(NormalEquations, TransposedProductOfEveryShapeLandsInItsBlockOnly) {
  const int shapes[][3] = {{2, 6, 6}, {2, 6, 1}, {2, 1, 6}, {2, 1, 1}, {2, 1, 9},
                           {3, 6, 6}, {15, 9, 6}, {1, 6, 1}, {2, 9, 1}};
  const int ld = 20, row = 3, column = 5;
  for (const auto& [name, addTransposedProduct] :
       variants(&normal_equations::addTransposedProduct,
                &normal_equations::addTransposedProductAvx2Fma,
                &normal_equations::addTransposedProductBaseline)) {
    for (const auto& shape : shapes) {
      const int m = shape[0], na = shape[1], nb = shape[2];
      const RowMatrix A = RowMatrix::Random(m, na), B = RowMatrix::Random(m, nb);
      Eigen::MatrixXd H = Eigen::MatrixXd::Random(ld, ld);
      Eigen::MatrixXd expected = H;
      expected.block(row, column, na, nb) += A.transpose() * B;
      addTransposedProduct(A.data(), na, B.data(), nb, m, H.data() + row + column * ld, ld);
      EXPECT_LT((H - expected).cwiseAbs().maxCoeff(), 1e-12)
          << name << ": m " << m << ", na " << na << ", nb " << nb;
    }
  }
}

TEST(NormalEquations, ScaledOuterProductGivesTheUpperTriangleOfItsBlocks) {
  // A landmark's coupling row: poses (the six-row path), a speed-bias-sized block, the time
  // offset's single column, with gaps between the blocks' columns.
  const std::vector<std::vector<int>> rows = {{6, 6, 1}, {1, 6, 9, 6}, {6}, {1}};
  const int ld = 40;
  const double scale = 0.37;
  for (const auto& [name, subtractScaledOuterProduct] :
       variants(&normal_equations::subtractScaledOuterProduct,
                &normal_equations::subtractScaledOuterProductAvx2Fma,
                &normal_equations::subtractScaledOuterProductBaseline)) {
    for (const std::vector<int>& sizes : rows) {
      std::vector<normal_equations::CouplingBlock> blocks;
      int offset = 2, row_size = 0;
      for (int size : sizes) {
        blocks.push_back({offset, size, row_size});
        offset += size + 3;
        row_size += size;
      }
      const Eigen::VectorXd w = Eigen::VectorXd::Random(row_size);
      Eigen::VectorXd dense = Eigen::VectorXd::Zero(ld);  // w at the blocks' columns
      for (const auto& block : blocks) dense.segment(block.offset, block.size) =
          w.segment(block.row_offset, block.size);
      Eigen::MatrixXd H = Eigen::MatrixXd::Random(ld, ld);
      Eigen::MatrixXd expected = H;
      expected.triangularView<Eigen::Upper>() -= scale * dense * dense.transpose();
      subtractScaledOuterProduct(w.data(), blocks, scale, H.data(), ld);
      // The solver reads the upper triangle; below it only the diagonal blocks may change.
      for (const auto& block : blocks) {
        auto diagonal_block = H.block(block.offset, block.offset, block.size, block.size);
        diagonal_block.triangularView<Eigen::StrictlyLower>() =
            expected.block(block.offset, block.offset, block.size, block.size);
      }
      const double error = (H - expected).cwiseAbs().maxCoeff();
      std::printf("  figure: Schur kernel (%s), %zu blocks: max error %.2e (threshold 1e-12)\n",
                  name, sizes.size(), error);
      EXPECT_LT(error, 1e-12) << name << ": blocks " << sizes.size();
    }
  }
}

TEST(NormalEquations, AccumulatorGivesTheUpperTriangleOfJtJAndJtr) {
  // A visual factor's blocks (two poses and the time offset, td first in the columns) and a
  // tall prior over three blocks.
  const std::vector<std::vector<int>> residual_blocks = {{6, 6, 1}, {6, 9, 6}};
  const std::vector<int> rows_of = {2, 21};
  for (size_t c = 0; c < residual_blocks.size(); ++c) {
    const std::vector<int>& sizes = residual_blocks[c];
    const int rows = rows_of[c];
    // Offsets: the last block first, then the others, to exercise the transposed branch.
    std::vector<int> offsets(sizes.size());
    int n = sizes.back();
    offsets.back() = 0;
    for (size_t k = 0; k + 1 < sizes.size(); ++k) {
      offsets[k] = n;
      n += sizes[k];
    }
    std::vector<RowMatrix> jacobians;
    std::vector<normal_equations::JacobianBlock> blocks;
    RowMatrix J = RowMatrix::Zero(rows, n);
    for (size_t k = 0; k < sizes.size(); ++k) {
      jacobians.push_back(RowMatrix::Random(rows, sizes[k]));
      J.middleCols(offsets[k], sizes[k]) = jacobians.back();
    }
    for (size_t k = 0; k < sizes.size(); ++k) {
      blocks.push_back({jacobians[k].data(), sizes[k], offsets[k]});
    }
    const Eigen::VectorXd r = Eigen::VectorXd::Random(rows);
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
    Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
    normal_equations::Accumulator accumulator;
    accumulator.add(blocks, rows, r.data(), H.data(), n, g.data());
    const Eigen::MatrixXd expected = J.transpose() * J;
    const Eigen::MatrixXd upper = H.triangularView<Eigen::Upper>();
    const Eigen::MatrixXd expected_upper = expected.triangularView<Eigen::Upper>();
    EXPECT_LT((upper - expected_upper).cwiseAbs().maxCoeff(), 1e-12) << "rows " << rows;
    EXPECT_LT((g - J.transpose() * r).cwiseAbs().maxCoeff(), 1e-12) << "rows " << rows;
    normal_equations::mirrorUpperTriangle(H);
    EXPECT_LT((H - expected).cwiseAbs().maxCoeff(), 1e-12) << "rows " << rows;
  }
}

// Triggs' correction must give 1/2 rho(|r|^2)'s gradient rho' J^T r and Gauss-Newton Hessian
// J^T (rho' I + 2 rho'' r r^T) J through r' and J' alone, for rho'' <= 0 (the plain sqrt(rho')
// scaling) and rho'' > 0; a locally quadratic loss leaves both untouched.
TEST(NormalEquations, RobustCorrectionMatchesTheLossGradientAndHessian) {
  const int rows = 2, cols = 6;
  const RowMatrix J = RowMatrix::Random(rows, cols);
  const Eigen::VectorXd r = Eigen::VectorXd::Random(rows);
  const double s = r.squaredNorm();
  // rho: Huber's outer region (rho'' < 0), a loss with rho'' > 0, Huber's inner region.
  const double norm = std::sqrt(s);
  const double losses[][3] = {{2.0 * norm - 1.0, 1.0 / norm, -0.5 / (s * norm)},
                              {s + 0.3 * s * s, 1.0 + 0.6 * s, 0.6},
                              {s, 1.0, 0.0}};
  for (const auto& rho : losses) {
    const normal_equations::RobustCorrection correction(rho, s);
    RowMatrix J_corrected = J;
    Eigen::VectorXd r_corrected = r;
    correction.correctJacobian(r, J_corrected.data(), cols);
    correction.correctResidual(r_corrected);
    const Eigen::VectorXd gradient = rho[1] * J.transpose() * r;
    const Eigen::MatrixXd hessian =
        J.transpose() * (rho[1] * Eigen::MatrixXd::Identity(rows, rows) +
                         2.0 * std::max(rho[2], 0.0) * r * r.transpose()) * J;
    const double gradient_error =
        (J_corrected.transpose() * r_corrected - gradient).cwiseAbs().maxCoeff();
    const double hessian_error =
        (J_corrected.transpose() * J_corrected - hessian).cwiseAbs().maxCoeff();
    std::printf("  figure: robust correction, rho'' %+.3f: gradient error %.2e, Hessian error "
                "%.2e (threshold 1e-12)\n", rho[2], gradient_error, hessian_error);
    EXPECT_LT(gradient_error, 1e-12) << "rho'' " << rho[2];
    EXPECT_LT(hessian_error, 1e-12) << "rho'' " << rho[2];
    EXPECT_EQ(correction.isIdentity(), rho[1] == 1.0 && rho[2] == 0.0) << "rho'' " << rho[2];
  }
}

}  // namespace
}  // namespace vins_estimator
