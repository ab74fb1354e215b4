// The counting global allocation functions (see allocation_counter.hpp). Defining malloc & co.
// in the executable interposes them for every shared library of the process (glibc supports
// this); they forward to glibc's own entry points (__libc_*), so the allocator is unchanged and
// operator new is counted once, not again as the malloc it calls.
//
// Sanitizer builds (EXO_SANITIZER_BUILD): the sanitizer's runtime owns malloc and operator new, so
// nothing is replaced; its allocator calls a hook on every allocation and free it serves
// (__sanitizer_install_malloc_and_free_hooks), which counts the same events of the counted
// threads (a realloc counts as an allocation and a free there). available() says whether the
// runtime took the hook.
#include "rt/allocation_counter.hpp"

#include <execinfo.h>
#include <stdio.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <new>

#ifndef EXO_SANITIZER_BUILD
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* pointer, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
void* __libc_valloc(std::size_t size);
void __libc_free(void* pointer);
}
#else
// compiler-rt's sanitizer_common interface (sanitizer/allocator_interface.h, not shipped by GCC).
extern "C" int __sanitizer_install_malloc_and_free_hooks(
    void (*malloc_hook)(const volatile void* pointer, std::size_t size),
    void (*free_hook)(const volatile void* pointer));
#endif

namespace {

// Plain data with constant initialisation: no TLS wrapper call, usable from the first malloc
// of a thread on.
__attribute__((tls_model("initial-exec"))) thread_local bool t_counted = false;

std::atomic<std::uint64_t> g_allocations{0};
std::atomic<std::uint64_t> g_deallocations{0};

constexpr int kFrames = 32;
struct Trace {
  void* frames[kFrames];
  int depth = 0;
  std::atomic<bool> ready{false};
};
// The first counted allocations' and frees' call stacks.
struct Traces {
  Trace slots[exo::rt::allocation_counter::kMaxBacktraces];
  std::atomic<std::size_t> next{0};
};
Traces g_allocation_traces, g_free_traces;

__attribute__((noinline)) void record_trace(Traces& traces) noexcept {
  const std::size_t slot = traces.next.fetch_add(1, std::memory_order_relaxed);
  if (slot >= exo::rt::allocation_counter::kMaxBacktraces) return;
  t_counted = false;  // backtrace() must not count (or record) itself
  traces.slots[slot].depth = backtrace(traces.slots[slot].frames, kFrames);
  traces.slots[slot].ready.store(true, std::memory_order_release);
  t_counted = true;
}

inline void on_allocation() noexcept {
  if (!t_counted) return;
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (g_allocation_traces.next.load(std::memory_order_relaxed) <
      exo::rt::allocation_counter::kMaxBacktraces) {
    record_trace(g_allocation_traces);
  }
}

inline void on_deallocation(void* pointer) noexcept {
  if (!t_counted || pointer == nullptr) return;
  g_deallocations.fetch_add(1, std::memory_order_relaxed);
  if (g_free_traces.next.load(std::memory_order_relaxed) <
      exo::rt::allocation_counter::kMaxBacktraces) {
    record_trace(g_free_traces);
  }
}

std::size_t recorded(const Traces& traces) noexcept {
  return std::min(traces.next.load(std::memory_order_relaxed),
                  exo::rt::allocation_counter::kMaxBacktraces);
}

void print(const Traces& traces, const char* what, int fd) {
  for (std::size_t i = 0; i < recorded(traces); ++i) {
    const Trace& trace = traces.slots[i];
    if (!trace.ready.load(std::memory_order_acquire)) continue;
    dprintf(fd, "%s %zu on a counted thread:\n", what, i + 1);
    backtrace_symbols_fd(trace.frames, trace.depth, fd);
  }
}

#ifndef EXO_SANITIZER_BUILD
void* allocate(std::size_t size) {
  on_allocation();
  if (size == 0) size = 1;
  for (;;) {
    if (void* pointer = __libc_malloc(size)) return pointer;
    std::new_handler handler = std::get_new_handler();
    if (handler == nullptr) throw std::bad_alloc();
    handler();
  }
}

void* allocate_aligned(std::size_t size, std::align_val_t alignment) {
  on_allocation();
  if (size == 0) size = 1;
  for (;;) {
    if (void* pointer = __libc_memalign(static_cast<std::size_t>(alignment), size)) return pointer;
    std::new_handler handler = std::get_new_handler();
    if (handler == nullptr) throw std::bad_alloc();
    handler();
  }
}

void deallocate(void* pointer) noexcept {
  on_deallocation(pointer);
  __libc_free(pointer);
}

constexpr bool kAvailable = true;
#else
void on_sanitizer_allocation(const volatile void*, std::size_t) { on_allocation(); }
void on_sanitizer_free(const volatile void* pointer) {
  on_deallocation(const_cast<void*>(pointer));
}
// Before main(): every thread that later asks to be counted is counted.
const bool kAvailable =
    __sanitizer_install_malloc_and_free_hooks(on_sanitizer_allocation, on_sanitizer_free) != 0;
#endif

}  // namespace

namespace exo::rt::allocation_counter {

bool available() noexcept { return kAvailable; }

void prepare() {
  void* frames[2];
  backtrace(frames, 2);
}

void count_this_thread(bool counted) noexcept { t_counted = counted; }
bool this_thread_counted() noexcept { return t_counted; }
std::uint64_t allocations() noexcept { return g_allocations.load(std::memory_order_relaxed); }
std::uint64_t deallocations() noexcept { return g_deallocations.load(std::memory_order_relaxed); }

std::size_t backtraces_recorded() noexcept {
  return recorded(g_allocation_traces) + recorded(g_free_traces);
}

void print_backtraces(int fd) {
  print(g_allocation_traces, "allocation", fd);
  print(g_free_traces, "free", fd);
}

}  // namespace exo::rt::allocation_counter

#ifndef EXO_SANITIZER_BUILD
// The C allocator.
extern "C" void* malloc(std::size_t size) {
  on_allocation();
  return __libc_malloc(size);
}
extern "C" void* calloc(std::size_t count, std::size_t size) {
  on_allocation();
  return __libc_calloc(count, size);
}
extern "C" void* realloc(void* pointer, std::size_t size) {
  on_allocation();
  return __libc_realloc(pointer, size);
}
extern "C" void* memalign(std::size_t alignment, std::size_t size) {
  on_allocation();
  return __libc_memalign(alignment, size);
}
extern "C" void* aligned_alloc(std::size_t alignment, std::size_t size) {
  on_allocation();
  return __libc_memalign(alignment, size);
}
extern "C" int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  if (alignment < sizeof(void*) || (alignment & (alignment - 1)) != 0) return EINVAL;
  on_allocation();
  void* pointer = __libc_memalign(alignment, size);
  if (pointer == nullptr) return ENOMEM;
  *out = pointer;
  return 0;
}
extern "C" void* valloc(std::size_t size) {
  on_allocation();
  return __libc_valloc(size);
}
extern "C" void free(void* pointer) { deallocate(pointer); }

// The C++ allocator: every replaceable form.
void* operator new(std::size_t size) { return allocate(size); }
void* operator new[](std::size_t size) { return allocate(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return allocate(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return allocate(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new(std::size_t size, std::align_val_t alignment) {
  return allocate_aligned(size, alignment);
}
void* operator new[](std::size_t size, std::align_val_t alignment) {
  return allocate_aligned(size, alignment);
}
void* operator new(std::size_t size, std::align_val_t alignment, const std::nothrow_t&) noexcept {
  try {
    return allocate_aligned(size, alignment);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t size, std::align_val_t alignment, const std::nothrow_t&) noexcept {
  try {
    return allocate_aligned(size, alignment);
  } catch (...) {
    return nullptr;
  }
}

void operator delete(void* pointer) noexcept { deallocate(pointer); }
void operator delete[](void* pointer) noexcept { deallocate(pointer); }
void operator delete(void* pointer, std::size_t) noexcept { deallocate(pointer); }
void operator delete[](void* pointer, std::size_t) noexcept { deallocate(pointer); }
void operator delete(void* pointer, const std::nothrow_t&) noexcept { deallocate(pointer); }
void operator delete[](void* pointer, const std::nothrow_t&) noexcept { deallocate(pointer); }
void operator delete(void* pointer, std::align_val_t) noexcept { deallocate(pointer); }
void operator delete[](void* pointer, std::align_val_t) noexcept { deallocate(pointer); }
void operator delete(void* pointer, std::size_t, std::align_val_t) noexcept { deallocate(pointer); }
void operator delete[](void* pointer, std::size_t, std::align_val_t) noexcept {
  deallocate(pointer);
}
void operator delete(void* pointer, std::align_val_t, const std::nothrow_t&) noexcept {
  deallocate(pointer);
}
void operator delete[](void* pointer, std::align_val_t, const std::nothrow_t&) noexcept {
  deallocate(pointer);
}
#endif  // EXO_SANITIZER_BUILD
