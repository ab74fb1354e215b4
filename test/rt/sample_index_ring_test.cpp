#include "rt/sample_index_ring.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <thread>

namespace {

using exo::rt::SampleIndexRing;

struct Truth {
  std::uint64_t index = 0;
  double value = 0.0;
};

TEST(SampleIndexRing, FindsByIndexWithinTheWindow) {
  SampleIndexRing<Truth> ring(4);
  EXPECT_EQ(ring.find(0), nullptr);
  ring.push(10, {10, 1.0});
  ring.push(11, {11, 2.0});
  const Truth* t = ring.find(10);
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->value, 1.0);
  ASSERT_NE(ring.find(11), nullptr);
  EXPECT_EQ(ring.find(12), nullptr);  // not arrived
  ring.push(14, {14, 5.0});           // same slot as 10: 10 is out of the window now
  EXPECT_EQ(ring.find(10), nullptr);
  ASSERT_NE(ring.find(14), nullptr);
  EXPECT_EQ(ring.find(14)->value, 5.0);
  EXPECT_EQ(ring.find(6), nullptr);  // slot of 14 and 10, other index
}

TEST(SampleIndexRing, CountsDropsWhenTheConsumerFallsBehind) {
  SampleIndexRing<Truth> ring(8, 2);
  EXPECT_TRUE(ring.push(1, {1, 1}));
  EXPECT_TRUE(ring.push(2, {2, 2}));
  EXPECT_FALSE(ring.push(3, {3, 3}));
  EXPECT_EQ(ring.dropped(), 1u);
  EXPECT_NE(ring.find(2), nullptr);
  EXPECT_EQ(ring.find(3), nullptr);
  EXPECT_TRUE(ring.push(3, {3, 3}));
  EXPECT_NE(ring.find(3), nullptr);
}

// The controller's pattern: truth k is published a moment before state k is processed; the
// producer runs at most 32 samples ahead, within the 64-sample window.
TEST(SampleIndexRing, ThreadedProducerAheadOfTheConsumer) {
  constexpr std::uint64_t kSamples = 100000;
  SampleIndexRing<Truth> ring(64);
  std::atomic<std::uint64_t> published{0}, consumed{0};
  std::thread producer([&] {
    for (std::uint64_t k = 1; k <= kSamples; ++k) {
      while (k - consumed.load() > 32) std::this_thread::yield();
      while (!ring.push(k, {k, static_cast<double>(k) * 0.5})) std::this_thread::yield();
      published.store(k);
    }
  });
  for (std::uint64_t k = 1; k <= kSamples; ++k) {
    while (published.load() < k) std::this_thread::yield();
    const Truth* t = ring.find(k);
    ASSERT_NE(t, nullptr) << k;
    ASSERT_EQ(t->index, k);
    ASSERT_EQ(t->value, static_cast<double>(k) * 0.5);
    consumed.store(k);
  }
  producer.join();
  EXPECT_EQ(ring.dropped(), 0u);
}

}  // namespace
