// The small vector types of the hand-written dense kernels (dense_cholesky.cc,
// normal_equations.cc) and the run-time choice of their AVX2 + FMA build.
//
// Why not Eigen: Eigen picks its SIMD width when it is compiled, and the whole project must
// compile Eigen like the Debian-built Ceres does (baseline x86-64, SSE2); mixing flags breaks
// Eigen's alignment and ODR assumptions. These kernels use GCC vector extensions instead, whose
// width follows the function's own target: each kernel body is an always-inline function,
// instantiated once in a target("avx2,fma") wrapper and once in a baseline one.
#pragma once

#include <cstring>

namespace vins_estimator {
namespace simd {

// Four doubles: one AVX2 register, two SSE2 registers in the baseline build.
typedef double Vec4 __attribute__((vector_size(32)));
typedef double Vec2 __attribute__((vector_size(16)));

#define VINS_SIMD_INLINE inline __attribute__((always_inline))

#if defined(__x86_64__) && defined(__GNUC__)
#define VINS_SIMD_AVX2_FMA __attribute__((target("avx2,fma")))
#else
#define VINS_SIMD_AVX2_FMA
#endif

// Unaligned loads and stores (memcpy compiles to one vector move).
VINS_SIMD_INLINE void load(Vec4& v, const double* p) { std::memcpy(&v, p, sizeof(Vec4)); }
VINS_SIMD_INLINE void load(Vec2& v, const double* p) { std::memcpy(&v, p, sizeof(Vec2)); }
VINS_SIMD_INLINE void store(double* p, const Vec4& v) { std::memcpy(p, &v, sizeof(Vec4)); }
VINS_SIMD_INLINE void store(double* p, const Vec2& v) { std::memcpy(p, &v, sizeof(Vec2)); }

// True where the AVX2 + FMA builds run: the CPU has both, and the environment variable
// VINS_CPU_BASELINE is not "1" (checked once per process). VINS_CPU_BASELINE=1 runs the baseline
// builds on any CPU: it reproduces, on this machine, the results of a CPU without AVX2 + FMA.
bool hasAvx2Fma();
// Which build runs, for logs: "AVX2 + FMA" or "baseline (...why...)".
const char* kernelBuildName();

}  // namespace simd
}  // namespace vins_estimator
