#pragma once
// The alignment that keeps a producer's and a consumer's hot atomics on separate cache lines
// (false sharing costs a cache-line transfer per access on the other core).
#include <cstddef>

namespace exo::rt {

// 64 bytes on every x86-64 and most AArch64 parts; std::hardware_destructive_interference_size
// is not reliable across GCC versions (it warns that it may change between builds).
constexpr std::size_t kCacheLine = 64;

}  // namespace exo::rt
