#pragma once
// How long a test waits for something to happen, scaled for the build tree. The sanitizer trees
// run the same work several times slower, so their tests get EXO_TEST_TIME_SCALE (4) in the
// environment and their CTest TIMEOUT times it (exo_test_timeout(), test/support/exo_ctest.cmake);
// the plain tree has 1. Only waits scale (discovery, a process starting or ending, a sample
// arriving): what a test asserts, and every time a test measures, stays the same in every tree.
#include <chrono>
#include <cstdlib>

namespace exo::test {

// EXO_TEST_TIME_SCALE from the environment: a whole number 1..100; 1 when unset or unreadable
// (a test run by hand outside CTest waits as in the plain tree).
inline int time_scale() {
  static const int scale = [] {
    const char* text = std::getenv("EXO_TEST_TIME_SCALE");
    if (text == nullptr) return 1;
    char* end = nullptr;
    const long value = std::strtol(text, &end, 10);
    if (end == text || *end != '\0' || value < 1 || value > 100) return 1;
    return static_cast<int>(value);
  }();
  return scale;
}

// A bound on how long something may take to happen, for this tree.
inline std::chrono::milliseconds scaled(std::chrono::milliseconds bound) {
  return bound * time_scale();
}

}  // namespace exo::test
