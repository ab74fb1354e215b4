#include "rt/pointer_exchange.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <thread>

namespace {

using exo::rt::PointerExchange;

constexpr std::uint64_t kAlive = 0x5AFEC0DE5AFEC0DEull;
constexpr std::uint64_t kDead = 0xDEADDEADDEADDEADull;

std::atomic<std::int64_t> g_live{0};

// An object that knows when it has been destroyed: a use after free reads kDead (or, under
// AddressSanitizer, is reported at once).
struct Versioned {
  explicit Versioned(std::uint64_t v) : version(v), version_copy(v) { g_live.fetch_add(1); }
  ~Versioned() {
    magic = kDead;
    g_live.fetch_sub(1);
  }
  Versioned(const Versioned&) = delete;
  Versioned& operator=(const Versioned&) = delete;
  volatile std::uint64_t magic = kAlive;
  std::uint64_t version;
  std::uint64_t payload[8]{1, 2, 3, 4, 5, 6, 7, 8};
  std::uint64_t version_copy;
};

TEST(PointerExchange, HandsOverTheNewestAndFreesWhatNobodyHolds) {
  g_live = 0;
  {
    PointerExchange<Versioned> x;
    EXPECT_EQ(x.acquire(), nullptr);
    EXPECT_EQ(x.held(), nullptr);
    x.publish(std::make_unique<Versioned>(1));
    EXPECT_EQ(g_live.load(), 1);
    Versioned* a = x.acquire();
    ASSERT_NE(a, nullptr);
    EXPECT_EQ(a->version, 1u);
    EXPECT_EQ(x.held(), a);
    EXPECT_EQ(x.acquire(), nullptr);  // nothing newer
    EXPECT_EQ(x.held(), a);

    // Two arrivals before the consumer looks: the first is replaced unseen and freed by the
    // producer; the held one survives.
    x.publish(std::make_unique<Versioned>(2));
    x.publish(std::make_unique<Versioned>(3));
    EXPECT_EQ(x.replaced_unseen(), 1u);
    EXPECT_EQ(g_live.load(), 2);  // held v1 + pending v3
    EXPECT_EQ(a->magic, kAlive);
    Versioned* b = x.acquire();
    ASSERT_NE(b, nullptr);
    EXPECT_EQ(b->version, 3u);
    EXPECT_EQ(g_live.load(), 2);  // v1 retired, not yet freed: the consumer never frees
    x.collect();                  // the producer side frees it
    EXPECT_EQ(g_live.load(), 1);
    x.publish(nullptr);  // ignored
    EXPECT_EQ(x.acquire(), nullptr);
    EXPECT_EQ(x.published(), 3u);
    EXPECT_EQ(x.taken(), 2u);
    x.publish(std::make_unique<Versioned>(4));  // left pending at destruction
  }
  EXPECT_EQ(g_live.load(), 0);  // the destructor frees held, pending and retired objects
}

TEST(PointerExchange, PublishDrainsTheReturnRingSoTheConsumerCanAlwaysRetire) {
  g_live = 0;
  {
    PointerExchange<Versioned> x;
    // No collect() by hand: publish() drains the return ring first, so the consumer can always
    // retire, and at most one retired object waits for the next publish.
    for (std::uint64_t v = 1; v <= 100; ++v) {
      x.publish(std::make_unique<Versioned>(v));
      Versioned* p = x.acquire();
      ASSERT_NE(p, nullptr);
      ASSERT_EQ(p->version, v);
      ASSERT_LE(g_live.load(), 3);  // held + at most one retired awaiting the next publish
    }
    EXPECT_EQ(x.retire_deferred(), 0u);
  }
  EXPECT_EQ(g_live.load(), 0);
}

// The stress the controller's old PolicyExchange failed: many thousands of arrivals as fast as
// possible and in bursts, against a consumer that dereferences and checks what it holds every
// iteration. Versions never go backwards; nothing it holds is ever freed; nothing leaks.
TEST(PointerExchange, StressRapidArrivalsAgainstARunningConsumer) {
  constexpr std::uint64_t kObjects = 50000;
  g_live = 0;
  std::uint64_t consumer_iterations = 0, switches = 0;
  {
    PointerExchange<Versioned> x;
    std::atomic<bool> producer_done{false};
    std::thread producer([&] {
      for (std::uint64_t v = 1; v <= kObjects; ++v) {
        x.publish(std::make_unique<Versioned>(v));
        // Bursts of back-to-back arrivals, then a pause that lets the consumer catch up.
        if (v % 500 == 0) std::this_thread::sleep_for(std::chrono::microseconds(200));
      }
      producer_done = true;
    });
    std::uint64_t last = 0;
    Versioned* held = nullptr;
    for (;;) {
      const bool done = producer_done.load();
      if (Versioned* p = x.acquire()) {
        held = p;
        ++switches;
      }
      if (held != nullptr) {
        ASSERT_EQ(held->magic, kAlive) << "the consumer holds a freed object";
        ASSERT_EQ(held->version, held->version_copy);
        ASSERT_EQ(held->payload[7], 8u);
        ASSERT_GE(held->version, last) << "versions went backwards";
        last = held->version;
      }
      ++consumer_iterations;
      if (done && held != nullptr && held->version == kObjects) break;
    }
    producer.join();
    EXPECT_EQ(last, kObjects);  // the newest always arrives
    EXPECT_EQ(x.published(), kObjects);
    EXPECT_EQ(x.taken() + x.replaced_unseen(), kObjects);
    EXPECT_EQ(x.retire_deferred(), 0u);
    EXPECT_LE(g_live.load(),
              1 + 1 + static_cast<std::int64_t>(PointerExchange<Versioned>::kRetiredCapacity));
  }
  EXPECT_EQ(g_live.load(), 0);
  EXPECT_GT(switches, 1u);
  EXPECT_GT(consumer_iterations, switches);
}

// Two producers' worth of timing in one: a producer that publishes pairs back-to-back (the
// exact interleaving of the old race: the consumer between loading and acknowledging) while the
// consumer spins as fast as it can.
TEST(PointerExchange, StressPairsOfArrivals) {
  constexpr std::uint64_t kPairs = 20000;
  g_live = 0;
  {
    PointerExchange<Versioned> x;
    std::atomic<bool> done{false};
    std::thread producer([&] {
      for (std::uint64_t v = 1; v <= 2 * kPairs; v += 2) {
        x.publish(std::make_unique<Versioned>(v));
        x.publish(std::make_unique<Versioned>(v + 1));
        std::this_thread::yield();
      }
      done = true;
    });
    Versioned* held = nullptr;
    std::uint64_t last = 0;
    while (!(done.load() && held != nullptr && held->version == 2 * kPairs)) {
      if (Versioned* p = x.acquire()) held = p;
      if (held != nullptr) {
        ASSERT_EQ(held->magic, kAlive);
        ASSERT_GE(held->version, last);
        last = held->version;
      }
    }
    producer.join();
  }
  EXPECT_EQ(g_live.load(), 0);
}

}  // namespace
