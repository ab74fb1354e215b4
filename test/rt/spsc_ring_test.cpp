#include "rt/spsc_ring.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <thread>

namespace {

using exo::rt::SpscRing;

TEST(SpscRing, KeepsFifoOrderAndRefusesWhenFull) {
  SpscRing<int> ring(3);
  EXPECT_EQ(ring.capacity(), 3u);
  EXPECT_TRUE(ring.empty());
  int out = -1;
  EXPECT_FALSE(ring.pop(out));
  EXPECT_EQ(out, -1);
  EXPECT_TRUE(ring.push(1));
  EXPECT_TRUE(ring.push(2));
  EXPECT_TRUE(ring.push(3));
  EXPECT_TRUE(ring.full());
  EXPECT_FALSE(ring.push(4));
  EXPECT_EQ(ring.size(), 3u);
  ASSERT_TRUE(ring.pop(out));
  EXPECT_EQ(out, 1);
  EXPECT_FALSE(ring.full());
  EXPECT_TRUE(ring.push(5));
  for (int expected : {2, 3, 5}) {
    ASSERT_TRUE(ring.pop(out));
    EXPECT_EQ(out, expected);
  }
  EXPECT_FALSE(ring.pop(out));
  EXPECT_TRUE(ring.empty());
}

TEST(SpscRing, WrapsAroundManyTimes) {
  SpscRing<std::uint64_t> ring(5);
  std::uint64_t next_in = 0, next_out = 0, out = 0;
  for (int round = 0; round < 1000; ++round) {
    const int n = 1 + round % 5;
    for (int i = 0; i < n; ++i) ASSERT_TRUE(ring.push(next_in++));
    for (int i = 0; i < n; ++i) {
      ASSERT_TRUE(ring.pop(out));
      ASSERT_EQ(out, next_out++);
    }
  }
  EXPECT_TRUE(ring.empty());
}

TEST(SpscRing, MovesNonTrivialItems) {
  SpscRing<std::string> ring(2);
  std::string s(100, 'x');
  EXPECT_TRUE(ring.push(std::move(s)));
  std::string out;
  ASSERT_TRUE(ring.pop(out));
  EXPECT_EQ(out, std::string(100, 'x'));
}

TEST(SpscRing, RejectsZeroCapacity) { EXPECT_THROW(SpscRing<int>(0), std::invalid_argument); }

// Producer retries on full: every item arrives exactly once and in order.
TEST(SpscRing, ThreadedHandOverIsLosslessAndOrderedWhenTheProducerRetries) {
  constexpr std::uint64_t kItems = 200000;
  SpscRing<std::uint64_t> ring(64);
  std::thread producer([&] {
    for (std::uint64_t i = 1; i <= kItems; ++i) {
      while (!ring.push(i)) std::this_thread::yield();
    }
  });
  std::uint64_t expected = 1, out = 0;
  while (expected <= kItems) {
    if (ring.pop(out)) {
      ASSERT_EQ(out, expected);
      ++expected;
    }
  }
  producer.join();
  EXPECT_TRUE(ring.empty());
}

// Producer never retries (the controller's transition queue): drops are counted by the caller;
// what arrives is in order and received + dropped == pushed.
TEST(SpscRing, ThreadedProducerThatNeverWaitsCountsDrops) {
  constexpr std::uint64_t kItems = 200000;
  struct Record {
    std::uint64_t sequence = 0;
    std::uint64_t check = 0;  // ~sequence: a torn copy would break it
  };
  SpscRing<Record> ring(16);
  std::uint64_t dropped = 0;
  std::atomic<bool> done{false};
  std::thread producer([&] {
    for (std::uint64_t i = 1; i <= kItems; ++i) {
      if (!ring.push(Record{i, ~i})) ++dropped;
    }
    done = true;
  });
  std::uint64_t received = 0, last = 0;
  Record r;
  for (;;) {
    const bool finished = done.load();
    while (ring.pop(r)) {
      ASSERT_EQ(r.check, ~r.sequence);
      ASSERT_GT(r.sequence, last);
      last = r.sequence;
      ++received;
    }
    if (finished) break;
  }
  producer.join();
  while (ring.pop(r)) ++received;
  EXPECT_EQ(received + dropped, kItems);
  EXPECT_GT(received, 0u);
}

}  // namespace
