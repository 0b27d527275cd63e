// The normal-equation kernels against plain Eigen products: every shape of addTransposedProduct
// (the fixed-size paths of the visual factors, the time offset's single column, the generic
// loop) writes A^T B into its block of a larger column-major H and nothing else; Accumulator::add
// gives the upper triangle of J^T J and J^T r for short and tall residuals.
#include "vins_estimator/normal_equations.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <vector>

namespace vins_estimator {
namespace {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

TEST(NormalEquations, TransposedProductOfEveryShapeLandsInItsBlockOnly) {
  const int shapes[][3] = {{2, 6, 6}, {2, 6, 1}, {2, 1, 6}, {2, 1, 1}, {2, 1, 9},
                           {3, 6, 6}, {15, 9, 6}, {1, 6, 1}, {2, 9, 1}};
  const int ld = 20, row = 3, column = 5;
  for (const auto& shape : shapes) {
    const int m = shape[0], na = shape[1], nb = shape[2];
    const RowMatrix A = RowMatrix::Random(m, na), B = RowMatrix::Random(m, nb);
    Eigen::MatrixXd H = Eigen::MatrixXd::Random(ld, ld);
    Eigen::MatrixXd expected = H;
    expected.block(row, column, na, nb) += A.transpose() * B;
    normal_equations::addTransposedProduct(A.data(), na, B.data(), nb, m,
                                           H.data() + row + column * ld, ld);
    EXPECT_LT((H - expected).cwiseAbs().maxCoeff(), 1e-12)
        << "m " << m << ", na " << na << ", nb " << nb;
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

}  // namespace
}  // namespace vins_estimator
