#include "vins_estimator/heap_retention.h"

#include <cstdlib>  // defines __GLIBC__ (through <features.h>) on glibc

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace vins_estimator {

void retainFreedHeapMemory() {
#if defined(__GLIBC__)
  constexpr int kMiB = 1 << 20;
  mallopt(M_MMAP_THRESHOLD, 64 * kMiB);   // blocks below this come from the heap
  mallopt(M_TRIM_THRESHOLD, 256 * kMiB);  // free heap tops are kept up to this size
  mallopt(M_TOP_PAD, 16 * kMiB);          // the heap grows in steps of this much
#endif
}

}  // namespace vins_estimator
