#pragma once
// SpscRing<T>: a single-producer / single-consumer lock-free ring of T, preallocated at
// construction. push() never blocks or allocates: a full ring returns false and the caller counts
// the drop. pop() never blocks: an empty ring returns false.
//
// Exactly one thread may call push() and one (other) thread pop(); size() and the capacity may be
// read from either. T is copied into and out of preallocated slots (copy/move assignment), so for a
// T whose assignment allocates (e.g. a std::vector member growing), the no-allocation promise is
// T's: keep such members at a reserved capacity, or hand over trivially-copyable records.
//
// Ordering: head_ (written by the producer) and tail_ (written by the consumer) are monotonic
// counters; the slot is counter % capacity. The producer's release store of head_ publishes the
// slot it wrote; the consumer's release store of tail_ hands the slot back. Each side caches the
// other's counter so the common case touches no shared cache line.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <utility>

#include "rt/cache_line.hpp"

namespace exo::rt {

template <class T>
class SpscRing {
 public:
  explicit SpscRing(std::size_t capacity)
      : capacity_(capacity), slots_(new T[capacity == 0 ? 1 : capacity]) {
    if (capacity == 0) throw std::invalid_argument("exo::rt::SpscRing: capacity must be > 0");
  }
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  // Producer thread only.
  bool push(const T& item) {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    if (head - cached_tail_ >= capacity_) {
      cached_tail_ = tail_.load(std::memory_order_acquire);
      if (head - cached_tail_ >= capacity_) return false;
    }
    slots_[head % capacity_] = item;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }
  bool push(T&& item) {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    if (head - cached_tail_ >= capacity_) {
      cached_tail_ = tail_.load(std::memory_order_acquire);
      if (head - cached_tail_ >= capacity_) return false;
    }
    slots_[head % capacity_] = std::move(item);
    head_.store(head + 1, std::memory_order_release);
    return true;
  }
  // Producer thread only: no free slot (a push now would fail).
  bool full() {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    if (head - cached_tail_ < capacity_) return false;
    cached_tail_ = tail_.load(std::memory_order_acquire);
    return head - cached_tail_ >= capacity_;
  }

  // Consumer thread only.
  bool pop(T& out) {
    const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == cached_head_) {
      cached_head_ = head_.load(std::memory_order_acquire);
      if (tail == cached_head_) return false;
    }
    out = std::move(slots_[tail % capacity_]);
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  // Items queued now (exact from a quiescent ring, a snapshot otherwise); any thread.
  std::size_t size() const {
    const std::uint64_t tail = tail_.load(std::memory_order_acquire);
    const std::uint64_t head = head_.load(std::memory_order_acquire);
    return head >= tail ? static_cast<std::size_t>(head - tail) : 0;
  }
  bool empty() const { return size() == 0; }
  std::size_t capacity() const { return capacity_; }

 private:
  const std::size_t capacity_;
  const std::unique_ptr<T[]> slots_;
  alignas(kCacheLine) std::atomic<std::uint64_t> head_{0};  // next slot to write (producer)
  std::uint64_t cached_tail_ = 0;                           // producer's view of tail_
  alignas(kCacheLine) std::atomic<std::uint64_t> tail_{0};  // next slot to read (consumer)
  std::uint64_t cached_head_ = 0;                           // consumer's view of head_
};

}  // namespace exo::rt
