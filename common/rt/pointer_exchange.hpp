#pragma once
// PointerExchange<T>: hands heap objects (decoded policies) from one producer thread (a DDS
// listener) to one real-time consumer thread (the 1 kHz control loop). The consumer always gets
// the newest object; it never allocates, never frees and never waits; an object is never freed
// while the consumer may still hold it.
//
//   producer:  exchange.publish(std::make_unique<Policy>(...));   // frees only retired objects
//   consumer:  if (T* newest = exchange.acquire()) use(newest);    // the held one is retired
//              T* held = exchange.held();                          // what it holds now
//
// Why nothing can be freed under the consumer (ownership by construction, no reference counting,
// no grace period): at every instant each object has exactly one owner, and only the producer
// deletes, and only objects it owns:
//   1. producer: publish() puts the object into `pending_` with one atomic exchange. What the
//      exchange returns was never taken by the consumer (the consumer empties the slot by
//      exchanging nullptr into it), so the producer owns it again and deletes it: a newer one
//      replaced it unseen.
//   2. consumer: acquire() takes the pending object with one atomic exchange(nullptr). Because
//      exchange is a single atomic read-modify-write, exactly one of the two sides obtains any
//      given pointer from the slot: the producer cannot "see" the object the consumer has just
//      taken, however close two arrivals are. This is what the old load-latest/store-acknowledged
//      protocol lacked: between the consumer's load and its acknowledgement the producer could
//      pop and free the object the consumer was about to use.
//   3. consumer: the object it held before moves into the `retired_` ring (consumer -> producer,
//      SpscRing: no allocation, no lock). The consumer stops using it at that moment (acquire()
//      documents it); the ring's release/acquire hand-over orders all of the consumer's reads of it
//      before the producer's delete.
//   4. producer: publish() and collect() pop the retired ring and delete what they pop.
// If the retired ring were full, acquire() keeps the object it holds and leaves the new one
// pending (step 2 is skipped), so nothing is ever dropped or freed by the consumer. It cannot be
// full in practice: each publish() drains the ring first, and between two drains the consumer can
// take at most two objects (the one pending at the drain and the one that publish adds), so
// kRetiredCapacity = 8 leaves ample margin; retire_deferred() counts it if it ever happens.
//
// Memory: at most pending + held + the retired ring's contents are alive. Destroy the exchange
// only after both threads have stopped using it; the destructor frees everything it owns.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>

#include "rt/spsc_ring.hpp"

namespace exo::rt {

template <class T>
class PointerExchange {
 public:
  static constexpr std::size_t kRetiredCapacity = 8;

  PointerExchange() : retired_(kRetiredCapacity) {}
  PointerExchange(const PointerExchange&) = delete;
  PointerExchange& operator=(const PointerExchange&) = delete;
  ~PointerExchange() {
    collect();
    delete pending_.exchange(nullptr, std::memory_order_acquire);
    delete held_;
  }

  // Producer thread only: `object` becomes the newest. Frees retired objects and the pending one
  // it replaces (never one the consumer holds). Null is ignored.
  void publish(std::unique_ptr<T> object) {
    collect();
    if (!object) return;
    T* replaced = pending_.exchange(object.release(), std::memory_order_acq_rel);
    published_.fetch_add(1, std::memory_order_relaxed);
    if (replaced != nullptr) {
      replaced_unseen_.fetch_add(1, std::memory_order_relaxed);
      delete replaced;
    }
  }
  // Producer thread only: frees the objects the consumer has retired (publish() does it too).
  void collect() {
    T* retired = nullptr;
    while (retired_.pop(retired)) delete retired;
  }

  // Consumer thread only. The newest object if one arrived since the last call (it is then held
  // until the next successful acquire()), else nullptr (the held object stays as it is). After a
  // non-null return the previously held object must not be used any more.
  T* acquire() {
    if (pending_.load(std::memory_order_relaxed) == nullptr) return nullptr;
    if (held_ != nullptr && retired_.full()) {
      retire_deferred_.fetch_add(1, std::memory_order_relaxed);
      return nullptr;  // keep what we hold; the new object stays pending (see step 3 above)
    }
    T* newest = pending_.exchange(nullptr, std::memory_order_acq_rel);
    if (newest == nullptr) return nullptr;
    if (held_ != nullptr) retired_.push(held_);  // cannot fail: not full, only we push
    held_ = newest;
    taken_.fetch_add(1, std::memory_order_relaxed);
    return newest;
  }
  // Consumer thread only: the object held now (nullptr before the first).
  T* held() const { return held_; }

  // Counters, any thread.
  std::uint64_t published() const { return published_.load(std::memory_order_relaxed); }
  std::uint64_t taken() const { return taken_.load(std::memory_order_relaxed); }
  // Replaced by a newer object before the consumer took it (freed by the producer).
  std::uint64_t replaced_unseen() const { return replaced_unseen_.load(std::memory_order_relaxed); }
  std::uint64_t retire_deferred() const { return retire_deferred_.load(std::memory_order_relaxed); }

 private:
  std::atomic<T*> pending_{nullptr};
  SpscRing<T*> retired_;  // consumer -> producer
  T* held_ = nullptr;     // consumer only
  std::atomic<std::uint64_t> published_{0}, taken_{0}, replaced_unseen_{0}, retire_deferred_{0};
};

}  // namespace exo::rt
