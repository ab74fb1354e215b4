#pragma once
// exo::dds's waits (dds/wait.hpp) with their bound scaled for the build tree
// (support/time_scale.hpp): for the tests that wait for discovery or a sample.
#include <chrono>
#include <cstdint>
#include <utility>

#include "dds/wait.hpp"
#include "support/time_scale.hpp"

namespace exo::test {

template <class Endpoint>
bool wait_for_matched(const Endpoint& endpoint, std::int32_t count,
                      std::chrono::milliseconds timeout) {
  return dds::wait_for_matched(endpoint, count, scaled(timeout));
}

template <class Condition>
bool wait_until(Condition condition, std::chrono::milliseconds timeout) {
  return dds::wait_until(std::move(condition), scaled(timeout));
}

}  // namespace exo::test
