// Counts the heap allocations of a test binary: including this header replaces the global
// operator new / delete with ones that count every allocation (operator new[] goes through
// operator new). Include it in exactly one source file of the binary: the replacements are
// ordinary (non-inline) definitions, as the language requires of replacement functions.
#pragma once

#include <atomic>
#include <cstdlib>
#include <new>

namespace vins_test {

inline std::atomic<long> g_heap_allocations{0};

// Allocations so far; take differences around the code under test.
inline long heapAllocations() { return g_heap_allocations.load(std::memory_order_relaxed); }

}  // namespace vins_test

void* operator new(std::size_t size) {
  vins_test::g_heap_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* memory = std::malloc(size == 0 ? 1 : size)) return memory;
  throw std::bad_alloc();
}
void operator delete(void* memory) noexcept { std::free(memory); }
void operator delete(void* memory, std::size_t) noexcept { std::free(memory); }
