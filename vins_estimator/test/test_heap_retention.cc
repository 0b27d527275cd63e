// retainFreedHeapMemory: large blocks come from the heap (not mmap) and stay there when freed.
#include "vins_estimator/heap_retention.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace vins_estimator {
namespace {

#if defined(__GLIBC__)
// Holds an 8 MB block (far above glibc's default mmap threshold, 128 kB), frees it, and reports
// whether it came from the heap and stayed there.
bool largeBlockStaysInTheHeap(const char* what) {
  constexpr size_t kBlock = 8u << 20;
  void* block = std::malloc(kBlock);
  if (block == nullptr) return false;
  std::memset(block, 1, kBlock);
  const struct mallinfo2 with_block = mallinfo2();
  std::free(block);
  const struct mallinfo2 after_free = mallinfo2();
  std::printf("  figure: %s: bytes in mmapped blocks while an 8 MB block is held = %zu "
              "(threshold 0), heap bytes kept after freeing it = %zu (threshold >= %zu)\n",
              what, with_block.hblkhd, after_free.arena, kBlock);
  std::fflush(stdout);
  return with_block.hblkhd == 0 && after_free.arena >= kBlock;  // not trimmed back to the kernel
}

// Each test runs in a child process, so it starts from glibc's defaults whatever ran before.
TEST(HeapRetention, LargeBlocksStayInTheHeap) {
  EXPECT_EXIT(
      {
        retainFreedHeapMemory();
        std::exit(largeBlockStaysInTheHeap("called once") ? 0 : 1);
      },
      ::testing::ExitedWithCode(0), "");
}

TEST(HeapRetention, CallingTwiceKeepsTheEffect) {
  EXPECT_EXIT(
      {
        retainFreedHeapMemory();
        retainFreedHeapMemory();
        std::exit(largeBlockStaysInTheHeap("called twice") ? 0 : 1);
      },
      ::testing::ExitedWithCode(0), "");
}

// The check itself can fail: without the call the block is mmapped.
TEST(HeapRetention, WithoutTheCallTheBlockIsMmapped) {
  EXPECT_EXIT(std::exit(largeBlockStaysInTheHeap("not called") ? 0 : 1),
              ::testing::ExitedWithCode(1), "");
}
#endif

}  // namespace
}  // namespace vins_estimator
