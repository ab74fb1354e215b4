#include "frame_recorder.hpp"

#include <chrono>
#include <stdexcept>
#include <utility>

#include "rt/realtime.hpp"

namespace exo::gateway {

FrameRecorder::FrameRecorder(const std::string& path, std::string interface,
                             std::int64_t realtime_offset_ns, std::size_t capacity_frames)
    : writer_(path),
      interface_(std::move(interface)),
      realtime_offset_ns_(realtime_offset_ns),
      ring_(capacity_frames + 1) {  // one slot stays empty to tell full from empty
  thread_ = std::thread([this] { run(); });
}

FrameRecorder::~FrameRecorder() {
  try {
    stop();
  } catch (...) {
    // A destructor must not throw; stop() was the place to see the error.
  }
}

bool FrameRecorder::record(const can_frame& frame, std::uint64_t monotonic_ns) noexcept {
  const std::size_t head = head_.load(std::memory_order_relaxed);
  const std::size_t next = (head + 1) % ring_.size();
  if (next == tail_.load(std::memory_order_acquire)) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  ring_[head] = Entry{monotonic_ns, frame};
  head_.store(next, std::memory_order_release);
  return true;
}

std::size_t FrameRecorder::drain() {
  std::size_t count = 0;
  std::size_t tail = tail_.load(std::memory_order_relaxed);
  while (tail != head_.load(std::memory_order_acquire)) {
    const Entry& entry = ring_[tail];
    writer_.write(std::chrono::nanoseconds(static_cast<std::int64_t>(entry.monotonic_ns) +
                                           realtime_offset_ns_),
                  interface_, entry.frame);
    tail = (tail + 1) % ring_.size();
    tail_.store(tail, std::memory_order_release);
    ++count;
  }
  written_.fetch_add(count, std::memory_order_relaxed);
  return count;
}

void FrameRecorder::run() {
  using namespace std::chrono_literals;
  rt::make_thread_normal();  // file I/O: off the bus loop's real-time priority
  auto last_flush = std::chrono::steady_clock::now();
  try {
    while (!stop_.load()) {
      if (drain() == 0) std::this_thread::sleep_for(2ms);
      // Flush a few times a second so a crash loses little and `tail -f` works.
      if (std::chrono::steady_clock::now() - last_flush > 250ms) {
        writer_.flush();
        last_flush = std::chrono::steady_clock::now();
      }
    }
    drain();
    writer_.flush();
  } catch (const std::exception& e) {
    error_ = e.what();
  }
}

void FrameRecorder::stop() {
  if (thread_.joinable()) {
    stop_.store(true);
    thread_.join();
  }
  if (!error_.empty()) {
    std::string error;
    std::swap(error, error_);
    throw std::runtime_error("recording failed: " + error);
  }
}

}  // namespace exo::gateway
