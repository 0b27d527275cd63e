// The reduced system's Cholesky kernel against Eigen's LLT: both compiled variants (AVX2 + FMA
// where this CPU has it, and the baseline) factorize SPD matrices of every size class the block
// loops distinguish (below one block, whole blocks, remainders; the window's ~170 columns) to
// U^T U = A, write only the upper triangle of a larger column-major array, and refuse matrices
// that are not positive definite or hold a NaN.
#include "vins_estimator/dense_cholesky.h"
#include "vins_estimator/simd.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace vins_estimator {
namespace {

using Factorize = std::function<bool(double*, int, int)>;

struct Variant {
  std::string name;
  Factorize factorize;
};

std::vector<Variant> variants() {
  std::vector<Variant> out{{"baseline", dense_cholesky::factorizeUpperBaseline},
                           {"dispatched", dense_cholesky::factorizeUpper}};
  if (simd::hasAvx2Fma()) out.push_back({"avx2_fma", dense_cholesky::factorizeUpperAvx2Fma});
  return out;
}

// A well-conditioned SPD matrix with the window's scale spread (diagonal 1e-2 .. 1e6).
Eigen::MatrixXd randomSpd(int n, unsigned seed) {
  std::srand(seed);
  const Eigen::MatrixXd J = Eigen::MatrixXd::Random(n + 3, n);
  Eigen::VectorXd scale(n);
  for (int i = 0; i < n; ++i) scale(i) = std::pow(10.0, -1.0 + 4.0 * (i % 7) / 6.0);
  return scale.asDiagonal() * (J.transpose() * J + Eigen::MatrixXd::Identity(n, n)) *
         scale.asDiagonal();
}

TEST(DenseCholesky, FactorsEverySizeLikeEigen) {
  const std::vector<int> sizes = {1, 2, 3, 4, 5, 7, 8, 9, 12, 15, 16, 17, 33, 64, 100, 172};
  for (const Variant& variant : variants()) {
    double worst_reconstruction = 0.0, worst_difference = 0.0;
    for (int n : sizes) {
      const Eigen::MatrixXd A = randomSpd(n, 7 + n);
      const int ld = n + 3;  // a leading dimension beyond n: the rows below n stay untouched
      Eigen::MatrixXd storage = Eigen::MatrixXd::Constant(ld, n, -7.0);
      storage.topRows(n).triangularView<Eigen::Upper>() = A;
      const Eigen::MatrixXd before = storage;
      ASSERT_TRUE(variant.factorize(storage.data(), n, ld)) << variant.name << " n=" << n;

      const Eigen::MatrixXd U = storage.topRows(n).triangularView<Eigen::Upper>();
      const Eigen::MatrixXd U_eigen = A.llt().matrixU();
      const double reconstruction = (U.transpose() * U - A).norm() / A.norm();
      const double difference = (U - U_eigen).norm() / U_eigen.norm();
      worst_reconstruction = std::max(worst_reconstruction, reconstruction);
      worst_difference = std::max(worst_difference, difference);
      EXPECT_LE(reconstruction, 1e-12) << variant.name << " n=" << n;
      EXPECT_LE(difference, 1e-10) << variant.name << " n=" << n;
      // Strictly lower triangle and the padding rows: as they were.
      for (int j = 0; j < n; ++j) {
        for (int i = j + 1; i < ld; ++i) {
          ASSERT_EQ(storage(i, j), before(i, j)) << variant.name << " n=" << n << " (" << i
                                                 << ", " << j << ")";
        }
      }
    }
    std::printf("  figure: %s, sizes 1-172: |U^T U - A| / |A| max %.1e (threshold 1e-12), "
                "|U - U_eigen| / |U_eigen| max %.1e (threshold 1e-10)\n",
                variant.name.c_str(), worst_reconstruction, worst_difference);
  }
}

TEST(DenseCholesky, VariantsAgreeToRounding) {
  const int n = 172;
  const Eigen::MatrixXd A = randomSpd(n, 3);
  Eigen::MatrixXd baseline = A, dispatched = A;
  ASSERT_TRUE(dense_cholesky::factorizeUpperBaseline(baseline.data(), n, n));
  ASSERT_TRUE(dense_cholesky::factorizeUpper(dispatched.data(), n, n));
  const Eigen::MatrixXd Ub = baseline.triangularView<Eigen::Upper>();
  const Eigen::MatrixXd Ud = dispatched.triangularView<Eigen::Upper>();
  const double difference = (Ub - Ud).norm() / Ub.norm();
  std::printf("  figure: baseline against dispatched build, n = 172: |dU| / |U| %.1e "
              "(threshold 1e-12)\n", difference);
  EXPECT_LE(difference, 1e-12);
}

TEST(DenseCholesky, RefusesMatricesThatAreNotPositiveDefinite) {
  for (const Variant& variant : variants()) {
    for (int n : {1, 4, 6, 9, 30}) {
      // Indefinite: one eigenvalue negative (the last pivot goes below zero).
      Eigen::MatrixXd A = randomSpd(n, 11 + n);
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(A);
      Eigen::VectorXd values = eig.eigenvalues();
      values(0) = -1.0;
      Eigen::MatrixXd indefinite = eig.eigenvectors() * values.asDiagonal() *
                                   eig.eigenvectors().transpose();
      EXPECT_FALSE(variant.factorize(indefinite.data(), n, n)) << variant.name << " n=" << n;

      // Singular: a zero row and column.
      Eigen::MatrixXd singular = A;
      singular.row(n / 2).setZero();
      singular.col(n / 2).setZero();
      EXPECT_FALSE(variant.factorize(singular.data(), n, n)) << variant.name << " n=" << n;

      // A NaN above the diagonal reaches a later pivot.
      Eigen::MatrixXd with_nan = A;
      with_nan(0, n - 1) = std::numeric_limits<double>::quiet_NaN();
      EXPECT_FALSE(variant.factorize(with_nan.data(), n, n)) << variant.name << " n=" << n;

      Eigen::MatrixXd with_inf = A;
      with_inf(n - 1, n - 1) = std::numeric_limits<double>::infinity();
      EXPECT_FALSE(variant.factorize(with_inf.data(), n, n)) << variant.name << " n=" << n;
    }
  }
}

TEST(DenseCholesky, SolvesLikeEigenThroughItsFactor) {
  // The window solver's use: U^T U x = b by two triangular solves on the factor.
  const int n = 101;
  const Eigen::MatrixXd A = randomSpd(n, 5);
  const Eigen::VectorXd b = Eigen::VectorXd::Random(n);
  Eigen::MatrixXd factor = A;
  ASSERT_TRUE(dense_cholesky::factorizeUpper(factor.data(), n, n));
  Eigen::VectorXd x = b;
  factor.transpose().triangularView<Eigen::Lower>().solveInPlace(x);
  factor.triangularView<Eigen::Upper>().solveInPlace(x);
  const Eigen::VectorXd expected = A.llt().solve(b);
  EXPECT_LE((x - expected).norm(), 1e-9 * expected.norm());
}

}  // namespace
}  // namespace vins_estimator
