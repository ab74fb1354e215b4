#include "rt/mailbox.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <thread>

namespace {

using exo::rt::Mailbox;
using namespace std::chrono_literals;

struct Sample {
  std::uint64_t sequence = 0;
  double values[6]{};  // all equal to sequence: a torn copy would mix two
};

Sample sample(std::uint64_t k) {
  Sample s;
  s.sequence = k;
  for (double& v : s.values) v = static_cast<double>(k);
  return s;
}

TEST(Mailbox, GivesTheNewestValueOnceAndCountsOverwrites) {
  Mailbox<int> box;
  int out = -1;
  EXPECT_FALSE(box.take(out));
  EXPECT_EQ(out, -1);
  box.write(1);
  EXPECT_TRUE(box.has_fresh());
  EXPECT_TRUE(box.take(out));
  EXPECT_EQ(out, 1);
  EXPECT_FALSE(box.has_fresh());
  EXPECT_FALSE(box.take(out));
  EXPECT_EQ(out, 1);
  box.write(2);
  box.write(3);
  box.write(4);
  EXPECT_TRUE(box.take(out));
  EXPECT_EQ(out, 4);
  EXPECT_FALSE(box.take(out));
  EXPECT_EQ(box.writes(), 4u);
  EXPECT_EQ(box.overwritten(), 2u);
}

TEST(Mailbox, WriteWithFillsInPlace) {
  Mailbox<Sample> box;
  box.write_with([](Sample& s) { s = sample(7); });
  Sample out;
  ASSERT_TRUE(box.take(out));
  EXPECT_EQ(out.sequence, 7u);
  EXPECT_EQ(out.values[5], 7.0);
}

TEST(Mailbox, WaitTakeTimesOutWithoutAValue) {
  Mailbox<int> box;
  int out = -1;
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(box.wait_take(out, 20ms));
  const auto waited = std::chrono::steady_clock::now() - start;
  EXPECT_GE(waited, 20ms);
  EXPECT_LT(waited, 2s);
  EXPECT_EQ(out, -1);
}

TEST(Mailbox, WaitTakeReturnsAValueAlreadyThereAtOnce) {
  Mailbox<int> box;
  box.write(5);
  int out = 0;
  const auto start = std::chrono::steady_clock::now();
  EXPECT_TRUE(box.wait_take(out, 5s));
  EXPECT_LT(std::chrono::steady_clock::now() - start, 1s);
  EXPECT_EQ(out, 5);
}

TEST(Mailbox, WaitTakeWakesOnAWriteFromAnotherThread) {
  Mailbox<int> box;
  std::thread writer([&] {
    std::this_thread::sleep_for(30ms);
    box.write(9);
  });
  int out = 0;
  const auto start = std::chrono::steady_clock::now();
  EXPECT_TRUE(box.wait_take(out, 10s));
  EXPECT_LT(std::chrono::steady_clock::now() - start, 5s);
  EXPECT_EQ(out, 9);
  writer.join();
}

// A reader waiting with a short timeout against a writer at full speed: no torn value, never an
// older value than one already seen, and no write is missed by more than the newest.
TEST(Mailbox, StressNeverTearsAndNeverGoesBackwards) {
  constexpr std::uint64_t kWrites = 200000;
  Mailbox<Sample> box;
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (std::uint64_t k = 1; k <= kWrites; ++k) {
      box.write(sample(k));
      if (k % 1000 == 0) std::this_thread::yield();
    }
    done = true;
  });
  Sample out;
  std::uint64_t last = 0, fresh = 0;
  while (!done.load() || box.has_fresh()) {
    if (box.wait_take(out, 1ms)) {
      for (double v : out.values) ASSERT_EQ(v, static_cast<double>(out.sequence));
      ASSERT_GT(out.sequence, last);
      last = out.sequence;
      ++fresh;
    }
  }
  writer.join();
  EXPECT_EQ(last, kWrites);  // the final value is always delivered
  EXPECT_EQ(fresh + box.overwritten(), kWrites);
}

// The controller's pattern: a 1 kHz-ish writer, a reader blocking up to 20 ms per value.
TEST(Mailbox, PacedWriterWakesAWaitingReaderEveryTime) {
  Mailbox<std::uint64_t> box;
  constexpr std::uint64_t kWrites = 200;
  std::thread writer([&] {
    for (std::uint64_t k = 1; k <= kWrites; ++k) {
      std::this_thread::sleep_for(1ms);
      box.write(k);
    }
  });
  std::uint64_t out = 0, last = 0, timeouts = 0;
  while (last < kWrites) {
    if (box.wait_take(out, 500ms)) {
      ASSERT_GT(out, last);
      last = out;
    } else {
      ++timeouts;
      ASSERT_LT(timeouts, 3u) << "the reader missed wake-ups";
    }
  }
  writer.join();
  EXPECT_EQ(timeouts, 0u);
}

}  // namespace
