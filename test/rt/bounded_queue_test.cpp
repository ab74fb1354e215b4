#include "rt/bounded_queue.hpp"

#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

namespace {

using exo::rt::BoundedQueue;

TEST(BoundedQueue, FifoBoundedAndCountsDrops) {
  BoundedQueue<int> q(3);
  int out = -1;
  EXPECT_FALSE(q.pop(out));
  EXPECT_TRUE(q.push(1));
  EXPECT_TRUE(q.push(2));
  EXPECT_TRUE(q.push(3));
  EXPECT_FALSE(q.push(4));
  EXPECT_FALSE(q.push(5));
  EXPECT_EQ(q.dropped(), 2u);
  ASSERT_TRUE(q.pop(out));
  EXPECT_EQ(out, 1);
  EXPECT_TRUE(q.push(6));
  std::vector<int> all;
  all.reserve(q.capacity());
  EXPECT_EQ(q.drain(all), 3u);
  EXPECT_EQ(all, (std::vector<int>{2, 3, 6}));
  EXPECT_FALSE(q.pop(out));
  EXPECT_EQ(q.dropped(), 2u);
}

TEST(BoundedQueue, WrapsAroundManyTimes) {
  BoundedQueue<std::uint64_t> q(7);
  std::uint64_t in = 0, expected = 0, out = 0;
  for (int round = 0; round < 2000; ++round) {
    for (int i = 0; i < 1 + round % 7; ++i) ASSERT_TRUE(q.push(in++));
    while (q.pop(out)) ASSERT_EQ(out, expected++);
  }
  EXPECT_EQ(expected, in);
  EXPECT_EQ(q.dropped(), 0u);
}

TEST(BoundedQueue, RejectsZeroCapacity) {
  EXPECT_THROW(BoundedQueue<int>(0), std::invalid_argument);
}

struct Item {
  std::uint32_t producer = 0;
  std::uint64_t sequence = 0;
  std::uint64_t check = 0;  // sequence * 31 + producer: a torn item breaks it
};

// Several producers that never wait, one consumer draining like the monitor's main thread:
// every item is received or counted as dropped, none twice, each producer's items in order.
TEST(BoundedQueue, StressManyProducersOneConsumer) {
  constexpr std::uint32_t kProducers = 4;
  constexpr std::uint64_t kPerProducer = 50000;
  BoundedQueue<Item> q(256);
  std::atomic<std::uint32_t> running{kProducers};
  std::vector<std::thread> producers;
  for (std::uint32_t p = 0; p < kProducers; ++p) {
    producers.emplace_back([&, p] {
      for (std::uint64_t k = 1; k <= kPerProducer; ++k) {
        q.push(Item{p, k, k * 31 + p});
        if (k % 256 == 0) std::this_thread::yield();  // bursts
      }
      running.fetch_sub(1);
    });
  }
  std::array<std::uint64_t, kProducers> last{};
  std::uint64_t received = 0;
  std::vector<Item> batch;
  batch.reserve(q.capacity());
  for (;;) {
    const bool finished = running.load() == 0;
    batch.clear();
    q.drain(batch);
    for (const Item& it : batch) {
      ASSERT_LT(it.producer, kProducers);
      ASSERT_EQ(it.check, it.sequence * 31 + it.producer);
      ASSERT_GT(it.sequence, last[it.producer]);
      last[it.producer] = it.sequence;
    }
    received += batch.size();
    if (finished && batch.empty()) break;
  }
  for (auto& t : producers) t.join();
  EXPECT_EQ(received + q.dropped(), kProducers * kPerProducer);
  EXPECT_GT(received, 0u);
}

// With room for everything, nothing is dropped across threads.
TEST(BoundedQueue, ThreadedWithoutOverflowLosesNothing) {
  constexpr std::uint64_t kItems = 20000;
  BoundedQueue<std::uint64_t> q(2 * kItems);
  std::thread a([&] {
    for (std::uint64_t k = 0; k < kItems; ++k) q.push(2 * k);
  });
  std::thread b([&] {
    for (std::uint64_t k = 0; k < kItems; ++k) q.push(2 * k + 1);
  });
  a.join();
  b.join();
  std::vector<std::uint64_t> all;
  all.reserve(2 * kItems);
  EXPECT_EQ(q.drain(all), 2 * kItems);
  EXPECT_EQ(q.dropped(), 0u);
  std::vector<bool> seen(2 * kItems, false);
  for (auto v : all) {
    ASSERT_LT(v, 2 * kItems);
    ASSERT_FALSE(seen[v]);
    seen[v] = true;
  }
}

}  // namespace
