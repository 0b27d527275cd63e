#include "vins_estimator/simd.h"

namespace vins_estimator {
namespace simd {

bool hasAvx2Fma() {
#if defined(__x86_64__) && defined(__GNUC__)
  // Also called from static initializers, possibly before libgcc's own CPU detection ran.
  static const bool supported = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  }();
  return supported;
#else
  return false;
#endif
}

}  // namespace simd
}  // namespace vins_estimator
