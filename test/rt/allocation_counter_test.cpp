// exo_allocation_counter (linked into this binary, as into exo-controller and exo-gateway):
// every allocation function counts on a counted thread, nothing counts elsewhere, and the first
// counted allocations leave a call stack.
#include "rt/allocation_counter.hpp"

#include <gtest/gtest.h>
#include <malloc.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <new>
#include <string>
#include <thread>
#include <vector>

namespace counter = exo::rt::allocation_counter;

namespace {

// Keeps the compiler from eliding an allocation it can see is unused.
void escape(void* p) { asm volatile("" : : "g"(p) : "memory"); }

struct alignas(64) CacheLineSized {
  char bytes[64];
};

// Counts what `body` allocates and frees on this thread, counted.
template <class Body>
std::pair<std::uint64_t, std::uint64_t> counted(Body&& body) {
  const std::uint64_t allocations = counter::allocations(), frees = counter::deallocations();
  counter::count_this_thread(true);
  body();
  counter::count_this_thread(false);
  return {counter::allocations() - allocations, counter::deallocations() - frees};
}

TEST(AllocationCounter, IsAvailableInPlainBuilds) {
  EXPECT_TRUE(counter::available());
  counter::prepare();
  EXPECT_FALSE(counter::this_thread_counted());
}

TEST(AllocationCounter, EveryOperatorNewAndDeleteCountsOnACountedThread) {
  const auto [allocations, frees] = counted([] {
    int* a = new int(1);
    escape(a);
    delete a;
    int* b = new int[8];
    escape(b);
    delete[] b;
    int* c = new (std::nothrow) int(2);
    escape(c);
    delete c;
    int* d = new (std::nothrow) int[4];
    escape(d);
    delete[] d;
    auto* e = new CacheLineSized;  // aligned new (alignment 64 > the default 16)
    escape(e);
    delete e;
    auto* f = new CacheLineSized[2];
    escape(f);
    delete[] f;
    auto* g = new (std::nothrow) CacheLineSized;
    escape(g);
    delete g;
    void* h = ::operator new(24);
    escape(h);
    ::operator delete(h, 24);  // sized
  });
  EXPECT_EQ(allocations, 8u);
  EXPECT_EQ(frees, 8u);
}

TEST(AllocationCounter, TheCAllocatorCountsToo) {
  const auto [allocations, frees] = counted([] {
    void* a = std::malloc(100);
    escape(a);
    void* b = std::calloc(4, 8);
    escape(b);
    a = std::realloc(a, 1000);
    escape(a);
    void* c = nullptr;
    if (posix_memalign(&c, 64, 128) == 0) escape(c);
    void* d = aligned_alloc(64, 128);
    escape(d);
    void* e = memalign(64, 64);
    escape(e);
    std::free(a);
    std::free(b);
    std::free(c);
    std::free(d);
    std::free(e);
    std::free(nullptr);  // not a free of anything
  });
  EXPECT_EQ(allocations, 6u);
  EXPECT_EQ(frees, 5u);
}

TEST(AllocationCounter, ContainersAreSeenThroughTheirAllocator) {
  std::vector<double> reserved;
  reserved.reserve(64);
  const auto [growing, unused] = counted([] {
    std::vector<double> v;
    for (int i = 0; i < 100; ++i) v.push_back(i);
    escape(v.data());
  });
  EXPECT_GT(growing, 3u);
  const auto [within_capacity, frees] = counted([&] {
    for (int i = 0; i < 64; ++i) reserved.push_back(i);
    reserved.clear();
  });
  EXPECT_EQ(within_capacity, 0u);
  EXPECT_EQ(frees, 0u);
}

TEST(AllocationCounter, OtherThreadsAreNotCounted) {
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> made{0};
  std::thread noisy([&] {
    while (!stop.load()) {
      auto p = std::make_unique<std::string>(100, 'x');
      escape(p.get());
      made.fetch_add(1);
    }
  });
  while (made.load() < 100) std::this_thread::yield();
  const auto [allocations, frees] = counted([] {
    for (int i = 0; i < 3; ++i) {
      int* p = new int(i);
      escape(p);
      delete p;
    }
  });
  stop = true;
  noisy.join();
  EXPECT_EQ(allocations, 3u);
  EXPECT_EQ(frees, 3u);
}

TEST(AllocationCounter, TheFirstCountedAllocationsAndFreesLeaveACallStack) {
  // Earlier tests counted allocations, so stacks are recorded; make sure of at least one.
  counted([] {
    int* p = new int(3);
    escape(p);
    delete p;
  });
  ASSERT_GE(counter::backtraces_recorded(), 1u);
  EXPECT_LE(counter::backtraces_recorded(), 2 * counter::kMaxBacktraces);  // allocations, frees
  char path[] = "/tmp/exo_allocation_backtraces_XXXXXX";
  const int fd = mkstemp(path);
  ASSERT_GE(fd, 0);
  counter::print_backtraces(fd);
  close(fd);
  FILE* f = std::fopen(path, "r");
  ASSERT_NE(f, nullptr);
  std::string text;
  char buffer[4096];
  while (const std::size_t n = std::fread(buffer, 1, sizeof buffer, f)) text.append(buffer, n);
  std::fclose(f);
  std::remove(path);
  EXPECT_NE(text.find("allocation 1 on a counted thread:"), std::string::npos) << text;
  EXPECT_NE(text.find("free 1 on a counted thread:"), std::string::npos) << text;
  EXPECT_NE(text.find("test_rt_allocation_counter"), std::string::npos) << text;
}

}  // namespace
