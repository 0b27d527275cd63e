#include "vins_estimator/dense_cholesky.h"

#include <cmath>
#include <cstddef>

#include "vins_estimator/simd.h"

namespace vins_estimator {
namespace dense_cholesky {
namespace {

using simd::load;
using simd::Vec4;

// The column-major upper triangle of U is the row-major lower triangle of U^T: column j holds
// U(0..j, j) contiguously, and U(k, j) = (A(k, j) - U(0..k-1, k) . U(0..k-1, j)) / U(k, k) is
// a dot product of two contiguous columns. This is the left-looking (column) Cholesky.

// sum_{i < len} x[i] * y[i].
VINS_SIMD_INLINE double dot(const double* x, const double* y, int len) {
  Vec4 s0 = {0.0, 0.0, 0.0, 0.0}, s1 = s0;
  int i = 0;
  for (; i + 8 <= len; i += 8) {
    Vec4 x0, x1, y0, y1;
    load(x0, x + i);
    load(x1, x + i + 4);
    load(y0, y + i);
    load(y1, y + i + 4);
    s0 += x0 * y0;
    s1 += x1 * y1;
  }
  s0 += s1;
  double sum = (s0[0] + s0[1]) + (s0[2] + s0[3]);
  for (; i < len; ++i) sum += x[i] * y[i];
  return sum;
}

// dots[r][c] = rows[r] . cols[c] over the first len entries, for two rows and four columns:
// each loaded vector feeds two or four products, which keeps the loads below the multiplies.
VINS_SIMD_INLINE void dot2x4(const double* r0, const double* r1, const double* const* cols,
                             int len, double dots[2][4]) {
  Vec4 acc[2][4];
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 4; ++c) acc[r][c] = Vec4{0.0, 0.0, 0.0, 0.0};
  }
  int i = 0;
  for (; i + 4 <= len; i += 4) {
    Vec4 x0, x1;
    load(x0, r0 + i);
    load(x1, r1 + i);
    for (int c = 0; c < 4; ++c) {
      Vec4 y;
      load(y, cols[c] + i);
      acc[0][c] += x0 * y;
      acc[1][c] += x1 * y;
    }
  }
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 4; ++c) {
      const Vec4& v = acc[r][c];
      dots[r][c] = (v[0] + v[1]) + (v[2] + v[3]);
    }
  }
  for (; i < len; ++i) {
    for (int c = 0; c < 4; ++c) {
      dots[0][c] += r0[i] * cols[c][i];
      dots[1][c] += r1[i] * cols[c][i];
    }
  }
}

// U(k, j) from the finished column k; false for a bad pivot on the diagonal (k == j).
VINS_SIMD_INLINE bool finishEntry(double* col_j, const double* col_k, int k, bool diagonal) {
  const double s = col_j[k] - dot(col_k, col_j, k);
  if (diagonal) {
    if (!(s > 0.0) || !std::isfinite(s)) return false;
    col_j[k] = std::sqrt(s);
  } else {
    col_j[k] = s / col_k[k];
  }
  return true;
}

VINS_SIMD_INLINE bool factorize(double* a, int n, int ld) {
  auto column = [a, ld](int j) { return a + static_cast<std::ptrdiff_t>(j) * ld; };
  int j0 = 0;
  // Four columns at a time: their entries above the block, two rows per pass, then the 4 x 4
  // triangle on the diagonal.
  for (; j0 + 4 <= n; j0 += 4) {
    double* cols[4] = {column(j0), column(j0 + 1), column(j0 + 2), column(j0 + 3)};
    // j0 is a multiple of four: the rows above the block come in pairs.
    for (int k = 0; k + 2 <= j0; k += 2) {
      const double* u_k = column(k);
      const double* u_k1 = column(k + 1);
      double dots[2][4];
      dot2x4(u_k, u_k1, cols, k, dots);
      // Row k + 1's dot above covers rows < k; row k's entry U(k, k + 1) U(k, j) completes it.
      for (int c = 0; c < 4; ++c) {
        const double upper = (cols[c][k] - dots[0][c]) / u_k[k];
        cols[c][k] = upper;
        cols[c][k + 1] = (cols[c][k + 1] - dots[1][c] - u_k1[k] * upper) / u_k1[k + 1];
      }
    }
    for (int r = j0; r < j0 + 4; ++r) {
      if (!finishEntry(column(r), column(r), r, true)) return false;
      for (int c = r + 1; c < j0 + 4; ++c) finishEntry(column(c), column(r), r, false);
    }
  }
  for (int j = j0; j < n; ++j) {
    for (int k = 0; k < j; ++k) finishEntry(column(j), column(k), k, false);
    if (!finishEntry(column(j), column(j), j, true)) return false;
  }
  return true;
}

}  // namespace

VINS_SIMD_AVX2_FMA bool factorizeUpperAvx2Fma(double* a, int n, int ld) {
  return factorize(a, n, ld);
}

bool factorizeUpperBaseline(double* a, int n, int ld) { return factorize(a, n, ld); }

bool factorizeUpper(double* a, int n, int ld) {
  return simd::hasAvx2Fma() ? factorizeUpperAvx2Fma(a, n, ld) : factorizeUpperBaseline(a, n, ld);
}

}  // namespace dense_cholesky
}  // namespace vins_estimator
