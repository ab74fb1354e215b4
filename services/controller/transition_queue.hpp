#pragma once
// The RL transitions from the 1 kHz control thread (producer) to the batch publisher thread
// (consumer): an rt::SpscRing, preallocated; push never allocates or blocks, a full ring returns
// false and the caller (ControllerCore) counts the drop.
#include <array>
#include <cstdint>

#include "rt/spsc_ring.hpp"

namespace exo::controller {

struct TransitionRecord {
  uint32_t joint = 0;
  std::array<float, 3> state{};
  std::array<float, 3> action{};
  float reward = 0.0f;
  std::array<float, 3> next_state{};
};

using TransitionQueue = rt::SpscRing<TransitionRecord>;

}  // namespace exo::controller
