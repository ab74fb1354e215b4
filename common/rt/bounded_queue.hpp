#pragma once
// BoundedQueue<T>: a bounded multi-producer / single-consumer queue that never blocks a producer:
// a full queue drops the item and counts it (dropped()). Preallocated; push() and pop() never
// allocate (for trivially-copyable T; otherwise T's assignment decides, as for SpscRing).
//
// Used where DDS listener threads (possibly several, one per reader) hand samples to a service's
// main thread, which drains the queue periodically (the monitor's 1 kHz logs, the learner's
// transition inbox).
//
// Algorithm: D. Vyukov's bounded MPMC queue. Every cell carries a sequence number: a cell at
// position p is free for the producer that claims p when seq == p, and holds an item for the
// consumer at p when seq == p + 1. Producers claim positions with a CAS on enqueue_pos_; the
// item is published by the release store of the cell's seq, so a consumer's acquire load of seq
// sees the whole item. Positions are 64-bit counters (they never wrap in practice); the cell is
// position % capacity, so any capacity works.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <utility>
#include <vector>

#include "rt/cache_line.hpp"

namespace exo::rt {

template <class T>
class BoundedQueue {
 public:
  explicit BoundedQueue(std::size_t capacity)
      : capacity_(capacity), cells_(new Cell[capacity == 0 ? 1 : capacity]) {
    if (capacity == 0) throw std::invalid_argument("exo::rt::BoundedQueue: capacity must be > 0");
    for (std::size_t i = 0; i < capacity_; ++i)
      cells_[i].sequence.store(i, std::memory_order_relaxed);
  }
  BoundedQueue(const BoundedQueue&) = delete;
  BoundedQueue& operator=(const BoundedQueue&) = delete;

  // Any thread. False (and counted) when the queue is full.
  bool push(const T& item) {
    std::uint64_t pos = enqueue_pos_.load(std::memory_order_relaxed);
    for (;;) {
      Cell& cell = cells_[pos % capacity_];
      const std::uint64_t seq = cell.sequence.load(std::memory_order_acquire);
      const auto diff = static_cast<std::int64_t>(seq - pos);
      if (diff == 0) {
        if (enqueue_pos_.compare_exchange_weak(pos, pos + 1, std::memory_order_relaxed)) {
          cell.item = item;
          cell.sequence.store(pos + 1, std::memory_order_release);
          return true;
        }
        // CAS failed: pos now holds the current position; retry.
      } else if (diff < 0) {
        dropped_.fetch_add(1, std::memory_order_relaxed);  // the consumer has not freed it: full
        return false;
      } else {
        pos = enqueue_pos_.load(std::memory_order_relaxed);  // another producer took it
      }
    }
  }

  // The single consumer thread. False when empty.
  bool pop(T& out) {
    const std::uint64_t pos = dequeue_pos_;
    Cell& cell = cells_[pos % capacity_];
    const std::uint64_t seq = cell.sequence.load(std::memory_order_acquire);
    if (seq != pos + 1) return false;  // empty, or the producer of pos has not finished writing
    out = std::move(cell.item);
    dequeue_pos_ = pos + 1;
    cell.sequence.store(pos + capacity_, std::memory_order_release);
    return true;
  }

  // The consumer: appends every queued item to `out` (no allocation while out.size() stays
  // within its reserved capacity). Returns the number moved.
  std::size_t drain(std::vector<T>& out) {
    std::size_t n = 0;
    T item;
    while (pop(item)) {
      out.push_back(std::move(item));
      ++n;
    }
    return n;
  }

  std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }
  std::size_t capacity() const { return capacity_; }

 private:
  struct Cell {
    std::atomic<std::uint64_t> sequence{0};
    T item{};
  };
  const std::size_t capacity_;
  const std::unique_ptr<Cell[]> cells_;
  alignas(kCacheLine) std::atomic<std::uint64_t> enqueue_pos_{0};
  alignas(kCacheLine) std::uint64_t dequeue_pos_ = 0;  // consumer only
  std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace exo::rt
