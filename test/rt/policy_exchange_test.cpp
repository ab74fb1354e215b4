// The controller's real pattern: the DDS thread decodes PolicySnapshot blobs into
// learning::Policy objects and publishes them; the control loop takes the newest and evaluates
// it (Policy::act) every iteration.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdint>
#include <memory>
#include <thread>
#include <vector>

#include "learning/mlp.hpp"
#include "learning/policy_snapshot.hpp"
#include "rt/pointer_exchange.hpp"

namespace {

using exo::learning::Activation;
using exo::learning::Mlp;
using exo::learning::Policy;
using exo::learning::PolicySnapshot;

std::vector<std::uint8_t> blob(std::uint64_t version) {
  Mlp actor({3, 16, 3}, Activation::kTanh);
  Eigen::VectorXd scale(3), low(3), high(3);
  scale << 1.0, 5.0, 50.0;
  low << 1.0, 0.0, 0.0;
  high << 10.0, 30.0, 3.0;
  return PolicySnapshot::encode(actor, scale, low, high, version);
}

TEST(PolicyExchange, ControlLoopAlwaysEvaluatesALiveNewestPolicy) {
  constexpr std::uint64_t kSnapshots = 5000;
  exo::rt::PointerExchange<Policy> exchange;
  std::atomic<bool> done{false};
  std::thread dds_thread([&] {
    for (std::uint64_t v = 1; v <= kSnapshots; ++v) {
      // As the controller's policy reader does: decode on the DDS thread, hand over by pointer.
      auto policy = std::make_unique<Policy>(PolicySnapshot::decode(blob(v)));
      exchange.publish(std::move(policy));
      if (v % 100 == 0) std::this_thread::yield();
    }
    done = true;
  });
  Policy* held = nullptr;
  std::uint64_t last_version = 0, evaluations = 0;
  const Eigen::Vector3d state(0.1, 0.5, 2.0);
  while (!(done.load() && held != nullptr && held->policy_version() == kSnapshots)) {
    if (Policy* p = exchange.acquire()) held = p;
    if (held == nullptr) continue;
    ASSERT_GE(held->policy_version(), last_version);
    last_version = held->policy_version();
    const Eigen::Vector3d a = held->act(state);
    ASSERT_TRUE(a.allFinite());
    ASSERT_GE(a(0), 1.0);
    ASSERT_LE(a(0), 10.0);
    ++evaluations;
  }
  dds_thread.join();
  EXPECT_EQ(last_version, kSnapshots);
  EXPECT_EQ(exchange.published(), kSnapshots);
  EXPECT_EQ(exchange.taken() + exchange.replaced_unseen(), kSnapshots);
  EXPECT_GT(evaluations, 0u);
}

}  // namespace
