#pragma once
// exo_allocation_counter: counts the heap allocations of the threads that ask for it, inside a
// running service (the controller's and the gateway's 1 kHz threads, --count-allocations).
//
// Linking the library replaces the executable's global allocation functions: every operator new
// and delete (plain, array, nothrow, aligned, sized) and malloc, calloc, realloc, memalign,
// posix_memalign, aligned_alloc, valloc and free (Eigen and C code allocate through malloc, not
// operator new). A thread that called count_this_thread(true) adds each of its allocations to one
// atomic total (and each free to another); every other thread pays one thread-local load per
// allocation. The first kMaxBacktraces counted allocations, and as many frees, also record their
// call stacks (backtrace(3); counting is off while it runs, so it cannot recurse), for
// print_backtraces(): an allocation or a free on a real-time thread is a bug (free takes the
// allocator's locks too), and the stack says whose.
//
// Link it only into the executables that use it (exo-controller, exo-gateway): it changes every
// allocation of the process. Sanitizer builds own the allocator: there nothing is replaced and the
// sanitizer allocator's hook counts the same events (allocation_counter.cpp).
#include <cstddef>
#include <cstdint>

namespace exo::rt::allocation_counter {

constexpr std::size_t kMaxBacktraces = 8;

// False only where a sanitizer runtime refused the allocation hook.
bool available() noexcept;

// Call once before counting starts, from a thread that may allocate: the first backtrace() loads
// the unwinder (dlopen, allocations), which must not happen inside a counted allocation.
void prepare();

// Marks the calling thread as counted (or not). Cheap; never allocates.
void count_this_thread(bool counted) noexcept;
bool this_thread_counted() noexcept;

// Totals over all counted threads since the process started. Any thread.
std::uint64_t allocations() noexcept;
std::uint64_t deallocations() noexcept;

// Call stacks of the first counted allocations and frees (at most kMaxBacktraces each), written
// to `fd` as "allocation N on a counted thread:" / "free N ..." and one line per frame
// ("exo-controller(+0x1f2a3) [0x...]": resolve with addr2line -f -C -e <executable> 0x1f2a3).
// Writes nothing when none was recorded. For shutdown or a thread that may block.
std::size_t backtraces_recorded() noexcept;
void print_backtraces(int fd);

}  // namespace exo::rt::allocation_counter
