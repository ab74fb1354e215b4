#pragma once
// Single-producer (the 1 kHz control thread) / single-consumer (the batch publisher thread)
// ring of RL transitions, preallocated: push never allocates or blocks; a full ring drops and
// the caller counts it.
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "controller/transition.hpp"

namespace exo::controller {

class TransitionQueue final : public TransitionSink {
 public:
  explicit TransitionQueue(size_t capacity) : slots_(capacity + 1) {}
  bool push(const TransitionRecord& t) override {
    const size_t head = head_.load(std::memory_order_relaxed);
    const size_t next = (head + 1) % slots_.size();
    if (next == tail_.load(std::memory_order_acquire)) return false;
    slots_[head] = t;
    head_.store(next, std::memory_order_release);
    return true;
  }
  bool pop(TransitionRecord& t) {
    const size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    t = slots_[tail];
    tail_.store((tail + 1) % slots_.size(), std::memory_order_release);
    return true;
  }

 private:
  std::vector<TransitionRecord> slots_;
  std::atomic<size_t> head_{0}, tail_{0};
};

}  // namespace exo::controller
