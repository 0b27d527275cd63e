// The estimator frees and reallocates the same large buffers every frame (marginalization
// matrices of a few hundred kB, Jacobian buffers). glibc serves such sizes by mmap and hands freed
// heap tops back to the kernel, so each frame faults the same pages in again, zero-filled: about
// 5% of an offline V1_02_medium run's CPU time, nearly all of it the estimator's. Keeping them
// costs a few tens of MB of resident memory.
#pragma once

namespace vins_estimator {

// Call once at program start; a no-op where the C library is not glibc.
void retainFreedHeapMemory();

}  // namespace vins_estimator
