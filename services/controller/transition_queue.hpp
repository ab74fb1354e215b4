#pragma once
// The RL transitions from the 1 kHz control thread (producer) to the batch publisher thread
// (consumer): an rt::SpscRing, preallocated; push never allocates or blocks, a full ring returns
// false and the caller (ControllerCore) counts the drop.
#include <cstddef>

#include "controller/transition.hpp"
#include "rt/spsc_ring.hpp"

namespace exo::controller {

class TransitionQueue final : public TransitionSink {
 public:
  explicit TransitionQueue(std::size_t capacity) : ring_(capacity) {}
  bool push(const TransitionRecord& t) override { return ring_.push(t); }  // control thread
  bool pop(TransitionRecord& t) { return ring_.pop(t); }                    // publisher thread

 private:
  rt::SpscRing<TransitionRecord> ring_;
};

}  // namespace exo::controller
