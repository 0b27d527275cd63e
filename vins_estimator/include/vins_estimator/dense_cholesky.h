// In-place Cholesky factorization of the window solver's reduced camera system (a dense
// symmetric positive-definite matrix of ~170 columns, factorized once per solver iteration).
//
// Eigen's LLT does the same arithmetic compiled for the baseline x86-64 ISA (SSE2: two doubles
// per instruction, no fused multiply-add; vins_estimator/simd.h says why). This kernel is compiled
// twice and picked at run time: AVX2 + FMA where the CPU has them, the baseline elsewhere.
#pragma once

namespace vins_estimator {
namespace dense_cholesky {

// Factorizes the n x n matrix A whose upper triangle is stored column-major at `a` (leading
// dimension ld >= n; entry (i, j), i <= j, at a[i + j * ld]) into A = U^T U with U upper
// triangular, written over the upper triangle. The strictly lower triangle is neither read nor
// written. Returns false (the upper triangle then partly overwritten) when a pivot is not finite
// and positive, i.e. A is not numerically positive definite.
bool factorizeUpper(double* a, int n, int ld);

// The two compiled variants, for tests and benchmarks: factorizeUpper() calls the first where
// simd::hasAvx2Fma(), else the second.
bool factorizeUpperAvx2Fma(double* a, int n, int ld);
bool factorizeUpperBaseline(double* a, int n, int ld);

}  // namespace dense_cholesky
}  // namespace vins_estimator
