// The learner service's core: validation, training, snapshots and checkpoints.
#include <gtest/gtest.h>

#include <cmath>

#include "learner_core.hpp"
#include "learning/policy_snapshot.hpp"

using namespace exo;

namespace {

std::vector<learner::TransitionSample> batch(int n, int joints) {
  std::vector<learner::TransitionSample> b;
  for (int i = 0; i < n; ++i) {
    learner::TransitionSample t;
    t.joint = static_cast<uint32_t>(i % joints);
    t.state[0] = 0.01f * static_cast<float>(i % 50);
    t.action[0] = 2.0f + static_cast<float>(i % 5);
    t.action[1] = 10.0f;
    t.action[2] = 1.0f;
    t.reward = -0.01f * static_cast<float>(i % 7);
    t.next_state[0] = t.state[0] + 0.01f;
    b.push_back(t);
  }
  return b;
}

}  // namespace

TEST(LearnerCore, RejectsNonFiniteAndForeignJointTransitions) {
  learner::LearnerCore core(learning::DdpgConfig{}, 4);
  auto b = batch(10, 4);
  b[3].reward = NAN;
  b[5].state[2] = INFINITY;
  b[7].joint = 9;
  EXPECT_EQ(core.add(b), 7u);
  EXPECT_EQ(core.counters().transitions_rejected, 3u);
  EXPECT_EQ(core.counters().transitions_received, 7u);
}

TEST(LearnerCore, RejectsActionsOutsideTheActionBox) {
  learner::LearnerCore core(learning::DdpgConfig{}, 1);  // box alpha [1, 10], P [0, 100], D [0, 10]
  auto b = batch(6, 1);
  b[0].action[0] = 1e6f;   // absurd alpha
  b[1].action[0] = 0.5f;   // alpha < 1
  b[2].action[1] = -3.0f;  // negative P
  b[3].action[2] = 10.0f;  // on the bound: in
  EXPECT_EQ(core.add(b), 3u);
  EXPECT_EQ(core.counters().transitions_rejected, 3u);
}

TEST(LearnerCore, TrainsOnceTheReplayIsFullEnoughAndSnapshotsDecode) {
  learner::LearnerCore core(learning::DdpgConfig{}, 1);
  core.add(batch(10, 1));
  EXPECT_EQ(core.train(5), 0);  // below the minimum replay size
  core.add(batch(200, 1));
  EXPECT_EQ(core.train(20), 20);
  const auto policy = learning::PolicySnapshot::decode(core.snapshot());
  EXPECT_EQ(policy.policy_version(), 20u);
  double actor = 0, critic = 0;
  core.recent_losses(actor, critic);
  EXPECT_TRUE(std::isfinite(actor));
  EXPECT_TRUE(std::isfinite(critic));
  core.recent_losses(actor, critic);
  EXPECT_TRUE(std::isnan(actor));  // nothing new since
}

TEST(LearnerCore, ResumesFromACheckpointWithVersionsContinuing) {
  learner::LearnerCore a(learning::DdpgConfig{}, 1);
  a.add(batch(300, 1));
  a.train(30);
  const auto bytes = a.checkpoint();
  learner::LearnerCore b(learning::DdpgConfig{}, 1);
  b.resume(bytes);
  EXPECT_EQ(b.policy_version(), 30u);
  b.train(5);
  EXPECT_EQ(b.policy_version(), 35u);
  a.train(5);
  EXPECT_EQ(a.snapshot(), b.snapshot());  // the resumed run continues bit-identically

  auto corrupt = bytes;
  corrupt[corrupt.size() / 2] ^= 0x40;
  learner::LearnerCore c(learning::DdpgConfig{}, 1);
  EXPECT_THROW(c.resume(corrupt), std::exception);
}
