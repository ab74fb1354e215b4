// The learner service's core: validation, training, snapshots and checkpoints; the joint identity
// of HUALEX's 4-state learner, against the in-process learner.
#include <gtest/gtest.h>

#include <cmath>

#include "controller/embedded_agents.hpp"
#include "learner_core.hpp"
#include "learning/policy_snapshot.hpp"
#include "learning/presets.hpp"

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

// HUALEX's preset, with the joint's identity unless told otherwise (whatever the default).
learning::DdpgConfig hualex_config(uint64_t seed,
                                   learning::HualexLearnerState state = learning::HualexLearnerState::kJointIdentity) {
  return learning::hualex_ddpg_config(seed, state);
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

// HUALEX's learner sees the joint's identity: the core appends each transition's joint feature
// to its state and next state, so fed the controller's transitions it learns bit for bit what
// the in-process learner (controller::DdpgRlAgent over the same DdpgAgent config) learns from the
// same transitions, and publishes a 4-input policy.
TEST(LearnerCore, AJointIdentityCoreLearnsWhatTheInProcessAgentLearnsBitForBit) {
  const learning::DdpgConfig config = hualex_config(5);
  ASSERT_EQ(config.state_dim, 4);
  learner::LearnerCore core(config, 4, learning::joint_features("hualex"));
  EXPECT_EQ(core.state_size(), 4);
  learning::DdpgAgent reference(config);
  controller::DdpgRlAgent in_process(reference, 0, false, learning::hualex_joint_features());
  // A learner that ignored the joint (zeros) is the control: its snapshots must differ.
  learner::LearnerCore blind(config, 4);

  // Transitions as the wire carries them (floats); the in-process agent gets the same values.
  std::vector<learner::TransitionSample> transitions;
  for (int i = 0; i < 400; ++i) {
    learner::TransitionSample t;
    t.joint = static_cast<uint32_t>(i % 4);
    const float phase = 0.05f * static_cast<float>(i / 4);
    const float scale = t.joint % 2 == 0 ? 0.4f : 0.6f;  // hip, knee
    t.state[0] = scale * std::sin(phase);
    t.state[1] = 6.0f * scale * std::cos(phase);
    t.state[2] = -36.0f * scale * std::sin(phase);
    t.action[0] = 2.0f + static_cast<float>(i % 5);
    t.action[1] = 20.0f + 10.0f * static_cast<float>(t.joint);
    t.action[2] = 1.0f;
    t.reward = -0.01f * static_cast<float>((i % 7) + (t.joint % 2 == 0 ? 0 : 3));
    for (int k = 0; k < 3; ++k) t.next_state[k] = 0.99f * t.state[k];
    transitions.push_back(t);
  }
  EXPECT_EQ(core.add(transitions), transitions.size());
  EXPECT_EQ(blind.add(transitions), transitions.size());
  for (const auto& t : transitions) {
    controller::TransitionRecord r;
    r.joint = t.joint;
    r.reward = t.reward;
    for (size_t k = 0; k < 3; ++k) {
      r.state[k] = t.state[k];
      r.action[k] = t.action[k];
      r.next_state[k] = t.next_state[k];
    }
    ASSERT_TRUE(in_process.observe(r));
  }
  EXPECT_EQ(core.train(30), 30);
  EXPECT_EQ(reference.train(30).updates_performed, 30);
  blind.train(30);
  EXPECT_EQ(core.snapshot(), reference.snapshot());
  EXPECT_NE(blind.snapshot(), reference.snapshot());
  EXPECT_EQ(learning::PolicySnapshot::decode(core.snapshot()).state_size(), 4);
}

// A checkpoint of another state size (a 3-state one from before HUALEX learned with the joint's
// identity, or the reverse) is refused with both sizes, and the core stays as it was.
TEST(LearnerCore, RefusesACheckpointOfAnotherStateSize) {
  learner::LearnerCore shared(hualex_config(3, learning::HualexLearnerState::kShared), 4);
  shared.add(batch(300, 4));
  shared.train(10);
  learner::LearnerCore identity(hualex_config(3), 4, learning::hualex_joint_features());
  try {
    identity.resume(shared.checkpoint());
    FAIL() << "a 3-state checkpoint was loaded into a 4-state learner";
  } catch (const learner::CheckpointStateSizeMismatch& e) {
    EXPECT_EQ(e.stored(), 3);
    EXPECT_EQ(e.expected(), 4);
  }
  EXPECT_EQ(identity.policy_version(), 0u);
  identity.add(batch(300, 4));
  identity.train(10);
  EXPECT_THROW(shared.resume(identity.checkpoint()), learner::CheckpointStateSizeMismatch);
  EXPECT_EQ(shared.policy_version(), 10u);
  // The same state size resumes.
  learner::LearnerCore again(hualex_config(3), 4, learning::hualex_joint_features());
  again.resume(identity.checkpoint());
  EXPECT_EQ(again.policy_version(), 10u);
  EXPECT_EQ(learning::checkpoint_state_dim(identity.checkpoint()), 4);
  EXPECT_THROW(learning::checkpoint_state_dim({'n', 'o', 'p', 'e', 0, 0}), std::runtime_error);
}

TEST(LearnerCore, RejectsOtherStateSizesAndNonFiniteFeatures) {
  learning::DdpgConfig five;
  five.state_dim = 5;
  five.state_scale = Eigen::VectorXd::Ones(5);
  EXPECT_THROW(learner::LearnerCore(five, 4), std::invalid_argument);
  learning::JointFeatures features = learning::hualex_joint_features();
  features[2] = NAN;
  EXPECT_THROW(learner::LearnerCore(hualex_config(1), 4, features), std::invalid_argument);
  EXPECT_EQ(learning::joint_features("1dof"), learning::JointFeatures{});
  EXPECT_EQ(learning::hualex_joint_features(), (learning::JointFeatures{-1.0, 1.0, -1.0, 1.0}));
}
