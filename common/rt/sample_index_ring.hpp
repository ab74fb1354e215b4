#pragma once
// SampleIndexRing<T>: recent values keyed by sample index, handed from one producer thread to one
// consumer thread (the controller's reward truth: SimTruth of sample k arrives on a DDS thread,
// the control loop needs the one of the state it is processing).
//
// The producer push()es (index, value) into an SpscRing; the consumer's find(index) first moves
// whatever arrived into its own window of `window` slots (slot = index % window), then looks the
// index up. Nothing is locked or allocated after construction; a full ring drops (dropped()),
// and a value older than the window is simply gone (find() returns nullptr).
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>

#include "rt/spsc_ring.hpp"

namespace exo::rt {

template <class T>
class SampleIndexRing {
 public:
  explicit SampleIndexRing(std::size_t window, std::size_t ring_capacity = 0)
      : ring_(ring_capacity == 0 ? window : ring_capacity),
        window_(window),
        slots_(new Slot[window == 0 ? 1 : window]) {
    if (window == 0) throw std::invalid_argument("exo::rt::SampleIndexRing: window must be > 0");
  }

  // Producer thread only. False (counted) if the consumer has fallen a whole ring behind.
  bool push(std::uint64_t sample_index, const T& value) {
    if (ring_.push(Entry{sample_index, value})) return true;
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }

  // Consumer thread only: the value of `sample_index`, or nullptr if it has not arrived (or was
  // overwritten by an index `window` later). Valid until the next find().
  const T* find(std::uint64_t sample_index) {
    Entry e;
    while (ring_.pop(e)) {
      Slot& slot = slots_[e.sample_index % window_];
      slot.used = true;
      slot.entry = e;
    }
    const Slot& slot = slots_[sample_index % window_];
    if (!slot.used || slot.entry.sample_index != sample_index) return nullptr;
    return &slot.entry.value;
  }

  std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }
  std::size_t window() const { return window_; }

 private:
  struct Entry {
    std::uint64_t sample_index = 0;
    T value{};
  };
  struct Slot {
    bool used = false;
    Entry entry;
  };
  SpscRing<Entry> ring_;
  std::size_t window_;
  std::unique_ptr<Slot[]> slots_;  // consumer only
  std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace exo::rt
