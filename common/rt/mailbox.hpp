#pragma once
// Mailbox<T>: newest-value hand-over from one writer thread to one reader thread (a triple
// buffer). The writer never waits for the reader; the reader gets the newest value written since
// its last take() and knows whether it is fresh. Values written in between are overwritten
// (counted in overwritten()): this is state, not a stream -- use SpscRing when every item counts.
//
// How: three slots. The writer owns one ("back"), the reader one ("front"), and the third sits in
// `middle_` together with a fresh bit. write() fills the back slot, then atomically swaps it into
// the middle (fresh); take() swaps its front slot with the middle only when the fresh bit is set.
// Each slot is owned by exactly one side at a time, so neither side ever sees a half-written value
// and neither ever waits: write() and take() are wait-free.
//
// Allocation: none after construction for trivially-copyable T (slots are assigned in place). For
// a non-trivial T (generated DDS types), write()/take() call T's copy assignment: it allocates only
// if T holds dynamic members (sequences, strings) that grow beyond what that slot already holds;
// fixed-size IDL types (arrays, scalars) never allocate. Prefer converting to a plain struct on the
// writer's side.
//
// wait_take(out, timeout) blocks the reader until a fresh value arrives or the timeout passes
// (the controller waits up to 20 ms for a joint state). Only that path uses a mutex/condition
// variable, to sleep; write() takes the mutex for the notification only when a reader is waiting,
// and the value itself never passes under the lock.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>

#include "rt/cache_line.hpp"

namespace exo::rt {

template <class T>
class Mailbox {
 public:
  Mailbox() = default;
  Mailbox(const Mailbox&) = delete;
  Mailbox& operator=(const Mailbox&) = delete;

  // Writer thread only.
  void write(const T& value) {
    slots_[back_] = value;
    publish();
  }
  // Writer thread only: fill the back slot in place (`fill(T&)`), then publish it. Saves a copy
  // of large messages; the slot holds an older value on entry.
  template <class Fill>
  void write_with(Fill&& fill) {
    fill(slots_[back_]);
    publish();
  }

  // Reader thread only. A fresh value into `out` (true), or false with `out` unchanged.
  bool take(T& out) {
    if (!take_front()) return false;
    out = slots_[front_];
    return true;
  }
  // Reader thread only: like take(), waiting up to `timeout` for a fresh value.
  template <class Rep, class Period>
  bool wait_take(T& out, std::chrono::duration<Rep, Period> timeout) {
    if (take(out)) return true;
    {
      std::unique_lock<std::mutex> lock(wake_mutex_);
      waiting_.store(true, std::memory_order_seq_cst);
      // The predicate runs under the mutex; write() sets the fresh bit before it takes the mutex
      // to notify, so a value written after this check cannot be missed.
      ready_.wait_for(lock, timeout,
                      [&] { return (middle_.load(std::memory_order_seq_cst) & kFresh) != 0; });
      waiting_.store(false, std::memory_order_relaxed);
    }
    return take(out);
  }
  // Reader thread only: a fresh value is waiting.
  bool has_fresh() const { return (middle_.load(std::memory_order_acquire) & kFresh) != 0; }

  std::uint64_t writes() const { return writes_.load(std::memory_order_relaxed); }
  // Values replaced by a newer one before the reader took them.
  std::uint64_t overwritten() const { return overwritten_.load(std::memory_order_relaxed); }

 private:
  static constexpr unsigned kIndex = 0x3u;
  static constexpr unsigned kFresh = 0x4u;

  void publish() {
    // seq_cst (exchange here, store of waiting_ and load of middle_ in wait_take): in their single
    // total order either the waiting reader's predicate sees the fresh bit, or this load sees
    // waiting_ and notifies under the mutex -- no lost wake-up.
    const unsigned previous = middle_.exchange(back_ | kFresh, std::memory_order_seq_cst);
    back_ = previous & kIndex;
    writes_.fetch_add(1, std::memory_order_relaxed);
    if (previous & kFresh) overwritten_.fetch_add(1, std::memory_order_relaxed);
    if (waiting_.load(std::memory_order_seq_cst)) {
      std::lock_guard<std::mutex> lock(wake_mutex_);
      ready_.notify_one();
    }
  }
  bool take_front() {
    if ((middle_.load(std::memory_order_relaxed) & kFresh) == 0) return false;
    front_ = middle_.exchange(front_, std::memory_order_acq_rel) & kIndex;
    return true;
  }

  T slots_[3]{};
  unsigned back_ = 0;                                    // writer-owned slot
  alignas(kCacheLine) std::atomic<unsigned> middle_{1};  // spare slot index | kFresh
  alignas(kCacheLine) unsigned front_ = 2;               // reader-owned slot
  std::atomic<std::uint64_t> writes_{0}, overwritten_{0};
  std::atomic<bool> waiting_{false};
  std::mutex wake_mutex_;
  std::condition_variable ready_;
};

}  // namespace exo::rt
