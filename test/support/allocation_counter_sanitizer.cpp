// The allocation counter of sanitizer builds (EXO_SANITIZE). ASan and TSan own malloc and
// operator new, so allocation_counter.cpp's replacements cannot be linked there; instead the
// sanitizer's allocator calls a hook on every allocation it serves (malloc, calloc, realloc and
// every operator new), which counts the same events. The hook is installed before main(); a
// runtime that refuses it aborts the test binary, so no allocation check passes by counting
// nothing (RtAllocation.TheCounterSeesAllocations checks the counter itself).
#include "allocation_counter.hpp"

#include <atomic>
#include <cstddef>
#include <cstdio>
#include <cstdlib>

// compiler-rt's sanitizer_common interface (sanitizer/allocator_interface.h, not shipped by GCC).
extern "C" int __sanitizer_install_malloc_and_free_hooks(
    void (*malloc_hook)(const volatile void* pointer, std::size_t size),
    void (*free_hook)(const volatile void* pointer));

namespace {

std::atomic<std::int64_t> allocation_count{0};

void count_allocation(const volatile void*, std::size_t) {
  allocation_count.fetch_add(1, std::memory_order_relaxed);
}

void ignore_free(const volatile void*) {}

bool install_hooks() {
  if (__sanitizer_install_malloc_and_free_hooks(count_allocation, ignore_free) == 0) {
    std::fprintf(stderr, "allocation counter: the sanitizer runtime refused the malloc hook\n");
    std::abort();
  }
  return true;
}

const bool hooks_installed = install_hooks();

}  // namespace

namespace exo::test {
std::int64_t allocations_so_far() {
  return hooks_installed ? allocation_count.load(std::memory_order_relaxed) : 0;
}
}  // namespace exo::test
