// Sanitizer builds: the sanitizer owns malloc and operator new, so nothing is replaced and
// nothing is counted (available() is false; the services say so when asked to count).
#include "rt/allocation_counter.hpp"

namespace exo::rt::allocation_counter {

bool available() noexcept { return false; }
void prepare() {}
void count_this_thread(bool) noexcept {}
bool this_thread_counted() noexcept { return false; }
std::uint64_t allocations() noexcept { return 0; }
std::uint64_t deallocations() noexcept { return 0; }
std::size_t backtraces_recorded() noexcept { return 0; }
void print_backtraces(int) {}

}  // namespace exo::rt::allocation_counter
