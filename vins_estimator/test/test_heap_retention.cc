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
TEST(HeapRetention, LargeBlocksStayInTheHeap) {
  retainFreedHeapMemory();
  constexpr size_t kBlock = 8u << 20;  // far above glibc's default mmap threshold (128 kB)
  void* block = std::malloc(kBlock);
  ASSERT_NE(block, nullptr);
  std::memset(block, 1, kBlock);
  const struct mallinfo2 with_block = mallinfo2();
  std::free(block);
  const struct mallinfo2 after_free = mallinfo2();
  std::printf("  figure: bytes in mmapped blocks while an 8 MB block is held = %zu (threshold 0)\n",
              with_block.hblkhd);
  std::printf("  figure: heap bytes kept after freeing it = %zu (threshold >= %zu)\n",
              after_free.arena, kBlock);
  EXPECT_EQ(with_block.hblkhd, 0u);
  EXPECT_GE(after_free.arena, kBlock);  // not trimmed back to the kernel
}
#endif

TEST(HeapRetention, CanBeCalledTwice) {
  retainFreedHeapMemory();
  retainFreedHeapMemory();
  void* block = std::malloc(1024);
  EXPECT_NE(block, nullptr);
  std::free(block);
}

}  // namespace
}  // namespace vins_estimator
