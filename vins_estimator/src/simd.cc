#include "vins_estimator/simd.h"

#include <cstdlib>
#include <cstring>

namespace vins_estimator {
namespace simd {

namespace {

bool baselineForced() {
  const char* value = std::getenv("VINS_CPU_BASELINE");
  return value != nullptr && std::strcmp(value, "1") == 0;
}

}  // namespace

bool hasAvx2Fma() {
  static const bool supported = [] {
    if (baselineForced()) return false;
#if defined(__x86_64__) && defined(__GNUC__)
    // Also called from static initializers, possibly before libgcc's own CPU detection ran.
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
    return false;
#endif
  }();
  return supported;
}

const char* kernelBuildName() {
  if (hasAvx2Fma()) return "AVX2 + FMA";
  return baselineForced() ? "baseline (VINS_CPU_BASELINE=1)"
                          : "baseline (no AVX2 + FMA on this CPU)";
}

}  // namespace simd
}  // namespace vins_estimator
