// After construction, none of the hand-over types allocates on either side (trivially-copyable
// items), so they may sit on the 1 kHz path.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <vector>

#include "rt/bounded_queue.hpp"
#include "rt/mailbox.hpp"
#include "rt/pointer_exchange.hpp"
#include "rt/spsc_ring.hpp"
#include "support/allocation_counter.hpp"

namespace {

struct Record {
  std::uint64_t index = 0;
  double values[8]{};
};

// The counter itself (the plain build's replaced allocation functions, or the sanitizer
// allocator's hook): a check of zero is worth nothing if the counter cannot see an allocation.
TEST(RtAllocation, TheCounterSeesAllocations) {
  exo::test::AllocationCounter counter;
  auto boxed = std::make_unique<Record>();
  void* volatile raw = std::malloc(64);  // volatile: the malloc/free pair is not optimised away
  std::vector<double> values(100);
  EXPECT_GE(counter.count(), 3);
  std::free(raw);
  EXPECT_NE(boxed.get(), nullptr);
  EXPECT_EQ(values.size(), 100u);
}

TEST(RtAllocation, SpscRingPushAndPopAllocateNothing) {
  exo::rt::SpscRing<Record> ring(16);
  Record r;
  exo::test::AllocationCounter counter;
  for (int i = 0; i < 100; ++i) {
    r.index = static_cast<std::uint64_t>(i);
    ring.push(r);
    if (i % 3 == 0) ring.pop(r);
  }
  while (ring.pop(r)) {
  }
  EXPECT_EQ(counter.count(), 0);
}

TEST(RtAllocation, MailboxWriteTakeAndWaitAllocateNothing) {
  exo::rt::Mailbox<Record> box;
  Record r;
  exo::test::AllocationCounter counter;
  for (int i = 0; i < 100; ++i) {
    r.index = static_cast<std::uint64_t>(i);
    box.write(r);
    box.take(r);
  }
  box.wait_take(r, std::chrono::milliseconds(1));  // times out
  box.write(r);
  box.wait_take(r, std::chrono::milliseconds(1));  // returns at once
  EXPECT_EQ(counter.count(), 0);
}

TEST(RtAllocation, BoundedQueuePushPopAndDrainIntoReservedStorageAllocateNothing) {
  exo::rt::BoundedQueue<Record> q(32);
  std::vector<Record> out;
  out.reserve(q.capacity());
  Record r;
  exo::test::AllocationCounter counter;
  for (int round = 0; round < 10; ++round) {
    for (int i = 0; i < 40; ++i) q.push(r);  // 8 dropped each round
    out.clear();
    q.drain(out);
  }
  EXPECT_EQ(counter.count(), 0);
  EXPECT_EQ(q.dropped(), 80u);
}

TEST(RtAllocation, PointerExchangeConsumerAllocatesNothing) {
  exo::rt::PointerExchange<Record> x;
  std::vector<std::unique_ptr<Record>> made;
  for (int i = 0; i < 10; ++i) made.push_back(std::make_unique<Record>());
  for (int i = 0; i < 10; ++i) {
    x.publish(std::move(made[static_cast<std::size_t>(i)]));
    exo::test::AllocationCounter counter;
    ASSERT_NE(x.acquire(), nullptr);
    EXPECT_EQ(x.acquire(), nullptr);
    EXPECT_EQ(counter.count(), 0);
  }
}

}  // namespace
