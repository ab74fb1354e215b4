// The controller shell's named pieces: state watchdog, loop timing, policy hand-over.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

#include "learning/mlp.hpp"
#include "learning/policy_snapshot.hpp"
#include "loop_timing.hpp"
#include "policy_handover.hpp"
#include "state_watchdog.hpp"

namespace {

using exo::controller::LoopTiming;
using exo::controller::PolicyHandover;
using exo::controller::StateWatchdog;
using Change = StateWatchdog::Change;

TEST(StateWatchdog, StartsDisabledAndReportsEachTransitionOnce) {
  StateWatchdog w(20.0);
  EXPECT_EQ(w.timeout(), std::chrono::microseconds(20000));
  EXPECT_TRUE(w.disabled());
  // Silence before the first state: already disabled, nothing to report.
  EXPECT_EQ(w.on_silence(), Change::kNone);
  EXPECT_EQ(w.on_state(), Change::kNone);  // the first state is not a resumption
  EXPECT_FALSE(w.disabled());
  EXPECT_EQ(w.on_state(), Change::kNone);
  EXPECT_EQ(w.on_silence(), Change::kLost);
  EXPECT_TRUE(w.disabled());
  EXPECT_EQ(w.on_silence(), Change::kNone);
  EXPECT_EQ(w.on_state(), Change::kResumed);
  EXPECT_FALSE(w.disabled());
  EXPECT_EQ(w.states(), 3u);
  EXPECT_EQ(w.silences(), 3u);
}

TEST(StateWatchdog, RejectsANonPositiveTimeout) {
  EXPECT_THROW(StateWatchdog(0.0), std::invalid_argument);
  EXPECT_THROW(StateWatchdog(-1.0), std::invalid_argument);
  EXPECT_EQ(StateWatchdog(0.5).timeout(), std::chrono::microseconds(500));
}

TEST(LoopTiming, MeasuresPeriodJitterAndMissesOverNewSamplesOnly) {
  LoopTiming t(true);
  std::uint64_t now = 1'000'000'000;
  EXPECT_TRUE(t.on_state(1, now));
  EXPECT_FALSE(t.on_state(1, now + 100'000));  // repeated sample: not new, not timed
  for (std::uint64_t k = 2; k <= 11; ++k) {
    now += (k % 2 == 0) ? 900'000 : 1'100'000;  // 0.9 / 1.1 ms alternating
    EXPECT_TRUE(t.on_state(k, now));
  }
  EXPECT_EQ(t.samples(), 11u);
  EXPECT_EQ(t.last_sample(), 11u);
  EXPECT_NEAR(t.mean_period_us(), 1000.0, 1e-9);
  EXPECT_NEAR(t.jitter_us(), 105.409, 1e-3);  // sample std of five 900s and five 1100s
  EXPECT_EQ(t.deadline_misses(), 0u);
  now += 3'000'000;  // a 3 ms gap: two periods missed
  t.on_state(12, now);
  EXPECT_EQ(t.deadline_misses(), 2u);
}

TEST(LoopTiming, LockstepCountsSamplesButMeasuresNothing) {
  LoopTiming t(false);
  t.on_state(1, 0);
  t.on_state(2, 50'000'000);
  EXPECT_EQ(t.samples(), 2u);
  EXPECT_EQ(t.mean_period_us(), 0.0);
  EXPECT_EQ(t.deadline_misses(), 0u);
}

// A sealed snapshot; `inputs` 4: a joint-identity actor (the joint's state and its feature).
std::vector<std::uint8_t> snapshot(std::uint64_t version, double alpha_high = 10.0, double p_low = 0.0,
                                   int inputs = 3) {
  exo::learning::Mlp actor({inputs, 8, 3}, exo::learning::Activation::kTanh);
  Eigen::VectorXd scale(inputs), low(3), high(3);
  scale.head<3>() << 1.0, 5.0, 50.0;
  if (inputs == 4) scale[3] = 1.0;
  low << 1.0, p_low, 0.0;
  high << alpha_high, 30.0, 3.0;
  return exo::learning::PolicySnapshot::encode(actor, scale, low, high, version);
}

// A snapshot whose actor takes another state size than the plant's learner builds is a counted
// rejection with both sizes in the reason, and the policy in force stays: a 4-input (joint
// identity) policy on the rig, a 3-input one on HUALEX.
TEST(PolicyHandover, RejectsSnapshotsOfAnotherStateSizeThanThePlantsLearner) {
  PolicyHandover rig;
  rig.set_state_size(3);
  auto rig_policy = snapshot(3);
  ASSERT_EQ(rig.on_snapshot(rig_policy.data(), rig_policy.size()), "");
  ASSERT_NE(rig.take_newest(), nullptr);
  auto joint_identity = snapshot(4, 10.0, 0.0, 4);
  const std::string error = rig.on_snapshot(joint_identity.data(), joint_identity.size());
  EXPECT_NE(error.find("policy v4: the actor takes 4 inputs (the joint's state and identity)"), std::string::npos)
      << error;
  EXPECT_NE(error.find("this controller's plant 3 inputs"), std::string::npos) << error;
  EXPECT_EQ(rig.take_newest(), nullptr);
  EXPECT_EQ(rig.rejected(), 1u);
  EXPECT_EQ(rig.wrong_state_size(), 1u);
  EXPECT_EQ(rig.received(), 1u);

  PolicyHandover hualex;
  hualex.set_state_size(4);
  auto old_learner = snapshot(5);
  EXPECT_NE(hualex.on_snapshot(old_learner.data(), old_learner.size()).find("takes 3 inputs"), std::string::npos);
  EXPECT_EQ(hualex.wrong_state_size(), 1u);
  ASSERT_EQ(hualex.on_snapshot(joint_identity.data(), joint_identity.size()), "");
  exo::learning::Policy* p = hualex.take_newest();
  ASSERT_NE(p, nullptr);
  EXPECT_TRUE(p->sees_joint_identity());
  EXPECT_TRUE(p->act(Eigen::Vector3d(0.1, 0.2, 0.3), 1.0).allFinite());

  // Unset: whatever the decoder accepts (3 or 4 inputs).
  PolicyHandover open;
  EXPECT_EQ(open.on_snapshot(joint_identity.data(), joint_identity.size()), "");
  EXPECT_EQ(open.on_snapshot(old_learner.data(), old_learner.size()), "");
}

TEST(PolicyHandover, RejectsSealedSnapshotsWhoseBoundsLeaveTheActionBox) {
  PolicyHandover h;
  h.set_action_box({1.0, 0.0, 0.0}, {10.0, 30.0, 3.0});
  auto wide = snapshot(5, 1e6);
  const std::string error = h.on_snapshot(wide.data(), wide.size());
  EXPECT_NE(error.find("action bounds of alpha"), std::string::npos) << error;
  auto negative_p = snapshot(6, 10.0, -1.0);
  EXPECT_NE(h.on_snapshot(negative_p.data(), negative_p.size()).find("of P"), std::string::npos);
  EXPECT_EQ(h.take_newest(), nullptr);
  EXPECT_EQ(h.rejected(), 2u);
  EXPECT_EQ(h.out_of_box(), 2u);
  auto exact = snapshot(7);  // the box itself is inside
  EXPECT_EQ(h.on_snapshot(exact.data(), exact.size()), "");
  EXPECT_EQ(h.received(), 1u);
  // Without a box any bounds the decoder accepts pass.
  PolicyHandover open;
  EXPECT_EQ(open.on_snapshot(wide.data(), wide.size()), "");
}

TEST(PolicyHandover, AcceptsValidSnapshotsAndRejectsCorruptOnesKeepingThePolicyInForce) {
  PolicyHandover h;
  EXPECT_EQ(h.take_newest(), nullptr);
  auto good = snapshot(7);
  EXPECT_EQ(h.on_snapshot(good.data(), good.size()), "");
  exo::learning::Policy* p = h.take_newest();
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->policy_version(), 7u);
  EXPECT_EQ(h.take_newest(), nullptr);

  auto bad = snapshot(8);
  bad[bad.size() / 2] ^= 0xFF;  // breaks the CRC
  EXPECT_NE(h.on_snapshot(bad.data(), bad.size()), "");
  EXPECT_NE(h.on_snapshot(bad.data(), 10), "");  // truncated
  EXPECT_EQ(h.take_newest(), nullptr);           // nothing new: version 7 stays in force
  EXPECT_EQ(p->policy_version(), 7u);
  EXPECT_EQ(h.received(), 1u);
  EXPECT_EQ(h.rejected(), 2u);

  auto v9 = snapshot(9), v10 = snapshot(10);
  h.on_snapshot(v9.data(), v9.size());
  h.on_snapshot(v10.data(), v10.size());
  exo::learning::Policy* newest = h.take_newest();
  ASSERT_NE(newest, nullptr);
  EXPECT_EQ(newest->policy_version(), 10u);
  EXPECT_EQ(h.superseded(), 1u);
}

// Snapshots arriving back-to-back on a DDS thread while the control thread evaluates the policy
// it holds at every iteration (run under ThreadSanitizer/AddressSanitizer via the rt trees).
TEST(PolicyHandover, BackToBackSnapshotsNeverPullThePolicyFromUnderTheControlLoop) {
  constexpr std::uint64_t kSnapshots = 2000;
  std::vector<std::vector<std::uint8_t>> blobs;
  for (std::uint64_t v = 1; v <= kSnapshots; ++v) blobs.push_back(snapshot(v));
  PolicyHandover h;
  std::atomic<bool> done{false};
  std::thread dds([&] {
    for (const auto& b : blobs) h.on_snapshot(b.data(), b.size());
    done = true;
  });
  exo::learning::Policy* held = nullptr;
  std::uint64_t last = 0;
  const Eigen::Vector3d s(0.1, 0.2, 0.3);
  while (!(done.load() && held != nullptr && held->policy_version() == kSnapshots)) {
    if (auto* p = h.take_newest()) held = p;
    if (held == nullptr) continue;
    ASSERT_GE(held->policy_version(), last);
    last = held->policy_version();
    ASSERT_TRUE(held->act(s).allFinite());
  }
  dds.join();
  EXPECT_EQ(h.received(), kSnapshots);
}

}  // namespace
