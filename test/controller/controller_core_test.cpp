// The controller core (one code path for the service and the simulator): gains from the agent at
// the RL rate, per-joint defaults otherwise, transitions with the DESIGN.md reward over the right
// samples, repeated samples answered without running the law, and no allocation per step; the
// snapshot-policy agent's fallbacks; the embedded actor-critic's training schedule.
#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

#include "controller/controller_core.hpp"
#include "controller/embedded_agents.hpp"
#include "controller/hualex_joint_controller.hpp"
#include "controller/rig_joint_controller.hpp"
#include "controller/snapshot_policy_agent.hpp"
#include "learning/ddpg_agent.hpp"
#include "learning/presets.hpp"
#include "support/allocation_counter.hpp"

using namespace exo;
using namespace exo::controller;

namespace {

// A preallocated sink: push never allocates until `capacity` transitions are held.
class RecordingSink final : public TransitionSink {
 public:
  explicit RecordingSink(size_t capacity) : capacity_(capacity) { records.reserve(capacity); }
  bool push(const TransitionRecord& t) override {
    if (records.size() >= capacity_) return false;
    records.push_back(t);
    return true;
  }
  std::vector<TransitionRecord> records;

 private:
  size_t capacity_;
};

// Forwards to the snapshot agent and records calls, to check what the core asks when.
std::unique_ptr<JointSpaceController> rig_law() {
  return std::make_unique<RigJointController>(control::MultiControllerConfig{},
                                              rig::ReferenceMotionConfig{});
}

JointStateInput state_at(uint64_t k, double pos = 0.1, double vel = 0.2, double acc = 0.3) {
  JointStateInput s;
  s.sample_index = k;
  s.joint_count = 1;
  s.joints[0] = {pos, vel, acc};
  return s;
}

learning::Policy make_policy(uint64_t seed) {
  learning::DdpgConfig c;
  c.seed = seed;
  learning::DdpgAgent agent(c);
  return learning::PolicySnapshot::decode(agent.snapshot());
}

SnapshotPolicyAgentConfig noiseless() {
  SnapshotPolicyAgentConfig c;
  c.exploration_std_initial = c.exploration_std_final = 0.0;
  return c;
}

// 31 samples (3 RL steps ended) of the HUALEX law in the core with `agent`, four joints moving
// alike; the core's counters after them.
ControllerCounters run_hualex_core(RlAgent& agent) {
  const auto assets = hualex::HualexAssets::load(std::string(EXO_SOURCE_DIR) + "/deploy");
  ControllerCore core(
      ControllerCoreConfig{},
      std::make_unique<HualexJointController>(assets, HualexJointControllerConfig{}), &agent);
  JointStateInput s;
  s.joint_count = 4;
  for (uint64_t k = 0; k <= 30; ++k) {
    s.sample_index = k;
    for (auto& j : s.joints) j = {0.2 * std::sin(0.01 * static_cast<double>(k)), 0.1, 0.0};
    core.step(s, {}, {}, 0.0);
  }
  return core.counters();
}

}  // namespace

TEST(ControllerCore, WithoutAnAgentRunsTheDefaultGainsThroughTheRigLaw) {
  ControllerCoreConfig c;
  ControllerCore core(c, rig_law(), nullptr);
  control::MultiController reference{control::MultiControllerConfig{}};
  rig::ReferenceMotion motion{rig::ReferenceMotionConfig{}};
  for (uint64_t k = 0; k < 50; ++k) {
    const auto s = state_at(k, 0.01 * static_cast<double>(k), 0.5, 1.0);
    const auto out = core.step(s, {}, {}, 0.0);
    const auto pred = motion.sample(static_cast<double>(k) * 0.001);
    const auto expected =
        reference.step(s.joints[0], {pred.position, pred.velocity}, c.default_gains[0]);
    EXPECT_DOUBLE_EQ(out.torques.torque[0], expected.torque) << k;
    EXPECT_EQ(out.gains[0].alpha, c.default_gains[0].alpha);
  }
  EXPECT_FALSE(core.learning());
  EXPECT_EQ(core.counters().transitions_queued, 0u);
  EXPECT_EQ(core.counters().default_gain_actions, 5u);  // one per RL step
}

TEST(ControllerCore, PolicyChoosesGainsAtTheRlRateAndHoldsThem) {
  RecordingSink sink(64);
  SnapshotPolicyAgent agent(noiseless(), sink);
  ControllerCore core(ControllerCoreConfig{}, rig_law(), &agent);
  auto policy = make_policy(3);
  agent.set_policy(&policy, 0.0);
  // The state names the policy at once, before any RL step has used it: the controller's status
  // reads policy_version() and policy_state() together.
  EXPECT_EQ(agent.policy_state(), PolicyState::kLearned);
  EXPECT_EQ(agent.policy_version(), policy.policy_version());
  control::MultiControllerGains held{};
  for (uint64_t k = 0; k < 30; ++k) {
    const auto s = state_at(k, 0.1 + 0.01 * static_cast<double>(k));
    const auto out = core.step(s, {}, {}, 0.5);
    if (k % 10 == 0) {
      EXPECT_TRUE(out.rl_step);
      const auto a = policy.act(
          Eigen::Vector3d(s.joints[0].position, s.joints[0].velocity, s.joints[0].acceleration));
      EXPECT_DOUBLE_EQ(out.gains[0].alpha, a(0));
      EXPECT_DOUBLE_EQ(out.gains[0].p, a(1));
      EXPECT_DOUBLE_EQ(out.gains[0].d, a(2));
      held = out.gains[0];
    } else {
      EXPECT_FALSE(out.rl_step);
      EXPECT_EQ(out.gains[0].alpha, held.alpha);
    }
  }
  EXPECT_EQ(agent.policy_state(), PolicyState::kLearned);
  EXPECT_EQ(core.counters().rl_steps, 3u);
  EXPECT_EQ(sink.records.size(), 2u);  // the steps that ended at samples 10 and 20
}

TEST(ControllerCore, StalePolicyFallsBackToTheJointsDefaultGains) {
  RecordingSink sink(64);
  SnapshotPolicyAgentConfig ac;
  ac.policy_timeout_s = 2.0;
  SnapshotPolicyAgent agent(ac, sink);
  ControllerCoreConfig c;
  c.default_gains[0] = {3.0, 7.0, 0.25};
  ControllerCore core(c, rig_law(), &agent);
  auto policy = make_policy(4);
  agent.set_policy(&policy, 10.0);
  core.step(state_at(0), {}, {}, 11.0);
  EXPECT_EQ(agent.policy_state(), PolicyState::kLearned);
  const auto out = core.step(state_at(10), {}, {}, 12.5);  // 2.5 s after the snapshot
  EXPECT_EQ(agent.policy_state(), PolicyState::kStale);
  EXPECT_EQ(out.gains[0].alpha, 3.0);
  EXPECT_EQ(out.gains[0].p, 7.0);
  EXPECT_EQ(out.gains[0].d, 0.25);
  EXPECT_EQ(core.counters().default_gain_actions, 1u);
  // A newer snapshot is fresh from its hand-over; taking the policy away leaves none.
  agent.set_policy(&policy, 12.6);
  EXPECT_EQ(agent.policy_state(), PolicyState::kLearned);
  agent.set_policy(nullptr, 12.7);
  EXPECT_EQ(agent.policy_state(), PolicyState::kMissing);
  EXPECT_EQ(agent.policy_version(), 0u);
}

TEST(ControllerCore, BeforeAnySnapshotItExploresAroundTheDefaultsInsideTheBox) {
  RecordingSink sink(64);
  SnapshotPolicyAgentConfig ac;
  ac.exploration_std_initial = 0.5;
  SnapshotPolicyAgent agent(ac, sink);
  ControllerCore core(ControllerCoreConfig{}, rig_law(), &agent);
  double min_alpha = 1e9, max_alpha = -1e9;
  for (uint64_t k = 0; k <= 500; ++k) {
    const auto out = core.step(state_at(k), {}, {}, 0.0);
    if (!out.rl_step) continue;
    EXPECT_GE(out.gains[0].alpha, ac.action_low[0]);
    EXPECT_LE(out.gains[0].alpha, ac.action_high[0]);
    EXPECT_GE(out.gains[0].p, ac.action_low[1]);
    min_alpha = std::min(min_alpha, out.gains[0].alpha);
    max_alpha = std::max(max_alpha, out.gains[0].alpha);
  }
  EXPECT_EQ(agent.policy_state(), PolicyState::kMissing);
  EXPECT_GT(max_alpha - min_alpha, 1.0);  // varied actions for the learner
  EXPECT_EQ(sink.records.size(), 50u);
}

TEST(ControllerCore, TheRewardCoversTheSamplesTheStepsGainsProduced) {
  // e = k x 1e-3 at sample k (truth), e' = 0: the step starting at sample 0 is rewarded over
  // samples 1..10, the one starting at 10 over 11..20.
  RecordingSink sink(64);
  SnapshotPolicyAgent agent(noiseless(), sink);
  ControllerCoreConfig c;
  c.reward_k1 = 1.0;
  c.reward_k2 = 2.0;
  ControllerCore core(c, rig_law(), &agent);
  TruthInput truth;
  truth.valid = true;
  for (uint64_t k = 0; k <= 20; ++k) {
    truth.sample_index = k;
    truth.pilot_position[0] = 1e-3 * static_cast<double>(k);
    core.step(state_at(k, 0.05 * static_cast<double>(k)), {}, truth, 0.0);
  }
  ASSERT_EQ(sink.records.size(), 2u);
  auto expected = [](int first, int last) {
    double sum = 0.0;
    for (int k = first; k <= last; ++k) sum += -(1e-3 * k) * (1e-3 * k);
    return sum / (last - first + 1);
  };
  EXPECT_NEAR(sink.records[0].reward, expected(1, 10), 1e-15);
  EXPECT_NEAR(sink.records[1].reward, expected(11, 20), 1e-15);
  EXPECT_DOUBLE_EQ(sink.records[0].state[0], 0.0);       // the estimated state at sample 0
  EXPECT_DOUBLE_EQ(sink.records[0].next_state[0], 0.5);  // ... and at sample 10
  EXPECT_DOUBLE_EQ(sink.records[1].state[0], 0.5);
  EXPECT_EQ(core.counters().truth_rewards, 20u);
  EXPECT_EQ(core.counters().fallback_rewards, 0u);
}

// The transition records the action that, unlimited, gives the torque the joint got: with the
// supervisor's torque limit biting, the gains scaled by the step's least-squares scale s of the
// applied on the demanded torque ((1 - 1/alpha') = s (1 - 1/alpha), P' = s P, D' = s D);
// unlimited, the chosen gains exactly; TransitionAction::kChosen records the chosen ones always.
TEST(ControllerCore, TransitionsRecordTheActionOfTheTorqueActuallyApplied) {
  for (const bool limited : {true, false}) {
    for (const auto recorded : {TransitionAction::kApplied, TransitionAction::kChosen}) {
      RecordingSink sink(64);
      SnapshotPolicyAgent agent(noiseless(), sink);
      ControllerCoreConfig c;
      c.transition_action = recorded;
      c.safety.limits.torque_limit_nm.fill(limited ? 0.05 : 100.0);
      c.safety.limits.torque_rate_limit_nm_per_s = 1e9;
      ControllerCore core(c, rig_law(), &agent);
      auto policy = make_policy(3);
      agent.set_policy(&policy, 0.0);
      double applied_dot_demanded = 0.0, demanded_squared = 0.0;
      control::MultiControllerGains chosen{};
      for (uint64_t k = 0; k <= 10; ++k) {
        const auto out = core.step(state_at(k, 0.3, 1.0 + 0.1 * static_cast<double>(k), 5.0), {}, {}, 0.5);
        if (k == 0) chosen = out.gains[0];
        if (k < 10) {
          const double demanded = out.torques.sac[0] + out.torques.pd[0];
          applied_dot_demanded += out.torques.torque[0] * demanded;
          demanded_squared += demanded * demanded;
        }
      }
      ASSERT_EQ(sink.records.size(), 1u);
      const auto& action = sink.records[0].action;
      const double scale = applied_dot_demanded / demanded_squared;
      if (limited && recorded == TransitionAction::kApplied) {
        ASSERT_LT(scale, 0.9) << "the limit must bite for this test to say anything";
        EXPECT_NEAR(1.0 - 1.0 / action[0], scale * (1.0 - 1.0 / chosen.alpha), 1e-12);
        EXPECT_NEAR(action[1], scale * chosen.p, 1e-12);
        EXPECT_NEAR(action[2], scale * chosen.d, 1e-12);
        EXPECT_EQ(core.counters().limited_transitions, 1u);
      } else {
        EXPECT_EQ(action[0], chosen.alpha);
        EXPECT_EQ(action[1], chosen.p);
        EXPECT_EQ(action[2], chosen.d);
        EXPECT_EQ(core.counters().limited_transitions, 0u);
      }
    }
  }
}

TEST(ControllerCore, WithoutTruthTheRewardFallsBackToThePrediction) {
  RecordingSink sink(64);
  SnapshotPolicyAgent agent(noiseless(), sink);
  ControllerCore core(ControllerCoreConfig{}, rig_law(), &agent);
  for (uint64_t k = 0; k <= 10; ++k) core.step(state_at(k), {}, {}, 0.0);
  EXPECT_EQ(core.counters().fallback_rewards, 10u);
  ASSERT_EQ(sink.records.size(), 1u);
  EXPECT_LT(sink.records[0].reward, 0.0);
}

// RewardWithoutTruth::kSkip (the simulated cluster, where the truth can arrive after the state): a
// sample without truth is left out of the step's reward, never scored against the prediction; a
// step with no truth at all gives no transition.
TEST(ControllerCore, WithSkipASampleWithoutTruthIsLeftOutOfTheReward) {
  RecordingSink sink(64);
  SnapshotPolicyAgent agent(noiseless(), sink);
  ControllerCoreConfig c;
  c.reward_without_truth = RewardWithoutTruth::kSkip;
  ControllerCore core(c, rig_law(), &agent);
  TruthInput truth;
  truth.valid = true;
  // Step 0 (rewarded over samples 1..10): truth only at the odd samples, e = 1e-3 k there.
  // Step 1 (samples 11..20): no truth at all.
  for (uint64_t k = 0; k <= 20; ++k) {
    truth.sample_index = k;
    truth.pilot_position[0] = 1e-3 * static_cast<double>(k);
    const bool has_truth = k >= 1 && k <= 10 && k % 2 == 1;
    core.step(state_at(k, 0.05 * static_cast<double>(k)), {}, has_truth ? truth : TruthInput{},
              0.0);
  }
  ASSERT_EQ(sink.records.size(), 1u);  // step 1 had no reward term: no transition
  double expected = 0.0;
  for (int k = 1; k <= 9; k += 2) expected += -(1e-3 * k) * (1e-3 * k) / 5.0;
  EXPECT_NEAR(sink.records[0].reward, expected, 1e-15);
  EXPECT_EQ(core.counters().truth_rewards, 5u);
  EXPECT_EQ(core.counters().fallback_rewards, 0u);
  EXPECT_EQ(core.counters().skipped_rewards, 15u);  // samples 2, 4, .., 10 and 11..20
  EXPECT_EQ(core.counters().rewardless_rl_steps, 1u);
}

TEST(ControllerCore, RepeatedSamplesGetTheSameAnswerWithoutRunningTheLaw) {
  // HUALEX's law needs increasing time: a repeated sample (a lock-step re-send) must not reach it.
  const auto assets = hualex::HualexAssets::load(std::string(EXO_SOURCE_DIR) + "/deploy");
  auto law = std::make_unique<HualexJointController>(assets, HualexJointControllerConfig{});
  ControllerCore core(ControllerCoreConfig{}, std::move(law), nullptr);
  JointStateInput s;
  s.joint_count = 4;
  for (auto& j : s.joints) j = {0.1, 0.5, 2.0};
  const auto first = core.step(s, {}, {}, 0.0);
  for (int i = 0; i < 4; ++i) {
    const auto again = core.step(s, {}, {}, 0.0);
    for (size_t j = 0; j < 4; ++j) EXPECT_EQ(again.torques.torque[j], first.torques.torque[j]);
  }
  EXPECT_EQ(core.counters().rl_steps, 1u);
  EXPECT_EQ(core.counters().repeated_samples, 4u);
  s.sample_index = 3;
  EXPECT_NO_THROW(core.step(s, {}, {}, 0.0));
  EXPECT_EQ(core.counters().skipped_samples, 2u);
}

TEST(ControllerCore, NonFiniteStateGivesZeroTorqueAndNoTransition) {
  RecordingSink sink(64);
  SnapshotPolicyAgent agent(noiseless(), sink);
  ControllerCore core(ControllerCoreConfig{}, rig_law(), &agent);
  core.step(state_at(0), {}, {}, 0.0);
  const auto out = core.step(state_at(10, NAN), {}, {}, 0.0);
  EXPECT_TRUE(out.torques.state_invalid);
  EXPECT_EQ(out.torques.torque[0], 0.0);
  EXPECT_TRUE(sink.records.empty());
  EXPECT_EQ(core.counters().unlearnable_rl_steps, 1u);
  // Learning resumes one full step after the state is finite again.
  for (uint64_t k = 11; k <= 30; ++k) core.step(state_at(k), {}, {}, 0.0);
  EXPECT_EQ(sink.records.size(), 1u);
}

TEST(ControllerCore, TheEmbeddedDdpgAgentTrainsOncePerRlStepOnEveryJointsTransition) {
  learning::DdpgConfig ac;
  ac.min_replay_size = 1;
  learning::DdpgAgent learner(ac);
  DdpgRlAgent agent(learner, 2);
  EXPECT_EQ(run_hualex_core(agent).transitions_queued, 12u);  // 3 steps ended x 4 joints
  ASSERT_FALSE(learner.loss_history().empty());
  EXPECT_EQ(learner.loss_history().back().transitions_observed, 12);
}

// Joint identity: a 4-state learner acts on (theta, theta', theta'', the joint's feature), so the
// same kinematics give a hip and a knee different gains; a 3-state learner cannot tell them apart.
TEST(ControllerCore, AJointIdentityLearnerSeesEachJointsFeature) {
  learning::DdpgConfig ac;
  ac.state_dim = 4;
  ac.state_scale = (Eigen::VectorXd(4) << 0.6, 5.0, 50.0, 1.0).finished();
  ac.output_layer_init_limit = 1.0;  // an untrained actor whose output visibly depends on its input
  ac.seed = 7;
  learning::DdpgAgent learner(ac);
  DdpgRlAgent agent(learner, 0, false, {-1.0, 1.0, -1.0, 1.0});
  const control::JointKinematics s{0.2, -0.5, 3.0};
  control::MultiControllerGains hip{}, knee{}, other_hip{};
  ASSERT_TRUE(agent.act(0, s, {}, 0.0, hip));
  ASSERT_TRUE(agent.act(1, s, {}, 0.0, knee));
  ASSERT_TRUE(agent.act(2, s, {}, 0.0, other_hip));
  const Eigen::VectorXd expected_hip = learner.act((Eigen::VectorXd(4) << 0.2, -0.5, 3.0, -1.0).finished(), false);
  const Eigen::VectorXd expected_knee = learner.act((Eigen::VectorXd(4) << 0.2, -0.5, 3.0, 1.0).finished(), false);
  EXPECT_EQ(hip.alpha, expected_hip(0));
  EXPECT_EQ(hip.p, expected_hip(1));
  EXPECT_EQ(knee.alpha, expected_knee(0));
  EXPECT_EQ(knee.d, expected_knee(2));
  EXPECT_NE(hip.alpha, knee.alpha);
  EXPECT_EQ(other_hip.alpha, hip.alpha);
  EXPECT_FALSE(agent.act(4, s, {}, 0.0, hip));  // no such joint

  learning::DdpgConfig three;
  three.output_layer_init_limit = 1.0;
  learning::DdpgAgent shared(three);
  DdpgRlAgent agnostic(shared, 0, false, {-1.0, 1.0, -1.0, 1.0});
  ASSERT_TRUE(agnostic.act(0, s, {}, 0.0, hip));
  ASSERT_TRUE(agnostic.act(1, s, {}, 0.0, knee));
  EXPECT_EQ(hip.alpha, knee.alpha);

  learning::DdpgConfig five = ac;
  five.state_dim = 5;
  five.state_scale = Eigen::VectorXd::Ones(5);
  learning::DdpgAgent wrong(five);
  EXPECT_THROW(DdpgRlAgent(wrong, 0), std::invalid_argument);
  EXPECT_THROW(DdpgRlAgent(learner, 0, false, {0.0, NAN, 0.0, 0.0}), std::invalid_argument);
}

namespace {

// What the core commands over `samples` samples of the HUALEX law with `agent`: every joint's
// gains and torques per sample. The four joints move alike, so only the joint's identity can
// make a policy choose differently for a hip and a knee.
struct HualexCoreTrace {
  std::vector<std::array<control::MultiControllerGains, kMaxJoints>> gains;
  std::vector<std::array<double, kMaxJoints>> torques;
};
HualexCoreTrace hualex_core_trace(RlAgent& agent, uint64_t samples) {
  const auto assets = hualex::HualexAssets::load(std::string(EXO_SOURCE_DIR) + "/deploy");
  ControllerCoreConfig config;
  // As exo-controller and the simulator run HUALEX: the small-gain check reports (it fails for
  // every alpha >= 2 there, stability_margin.hpp), so the learned gains stay in force.
  config.stability_check = StabilityCheck::kReport;
  config.stability_models = stability_models_for("hualex");
  ControllerCore core(
      config, std::make_unique<HualexJointController>(assets, HualexJointControllerConfig{}), &agent);
  HualexCoreTrace trace;
  JointStateInput s;
  s.joint_count = 4;
  for (uint64_t k = 0; k < samples; ++k) {
    s.sample_index = k;
    const double t = 0.001 * static_cast<double>(k);
    for (auto& j : s.joints) j = {0.3 * std::sin(6.0 * t), 1.8 * std::cos(6.0 * t), -10.8 * std::sin(6.0 * t)};
    const auto out = core.step(s, {}, {}, t);
    trace.gains.push_back(out.gains);
    trace.torques.push_back(out.torques.torque);
  }
  return trace;
}

}  // namespace

// The distributed path acts as the in-process one: a policy snapshot of a joint-identity learner,
// evaluated by the controller's SnapshotPolicyAgent with each joint's feature (no exploration),
// commands bit for bit what the same learner commands in process through DdpgRlAgent
// (deterministic, no updates). And the feature really reaches the policy: the hips' gains differ
// from the knees' although the four joints move alike.
TEST(ControllerCore, ASnapshotOfAJointIdentityLearnerActsPerJointAsTheLearnerInProcess) {
  learning::DdpgConfig ac =
      learning::hualex_ddpg_config(9, learning::HualexLearnerState::kJointIdentity);
  ac.output_layer_init_limit = 1.0;  // an untrained actor whose output visibly depends on its input
  learning::DdpgAgent learner(ac);
  DdpgRlAgent in_process(learner, 0, false, learning::hualex_joint_features());
  const HualexCoreTrace expected = hualex_core_trace(in_process, 101);

  learning::Policy policy = learning::PolicySnapshot::decode(learner.snapshot());
  ASSERT_EQ(policy.state_size(), 4);
  RecordingSink sink(64);
  SnapshotPolicyAgentConfig config = noiseless();
  config.action_low = {1.0, 0.0, 0.0};
  config.action_high = {8.0, 200.0, 8.0};
  config.joint_features = learning::joint_features("hualex");
  SnapshotPolicyAgent distributed(config, sink);
  distributed.set_policy(&policy, 0.0);
  const HualexCoreTrace actual = hualex_core_trace(distributed, 101);
  EXPECT_EQ(distributed.policy_state(), PolicyState::kLearned);

  ASSERT_EQ(actual.gains.size(), expected.gains.size());
  for (size_t k = 0; k < expected.gains.size(); ++k) {
    for (size_t j = 0; j < 4; ++j) {
      ASSERT_EQ(actual.gains[k][j].alpha, expected.gains[k][j].alpha) << "sample " << k << " joint " << j;
      ASSERT_EQ(actual.gains[k][j].p, expected.gains[k][j].p) << "sample " << k << " joint " << j;
      ASSERT_EQ(actual.gains[k][j].d, expected.gains[k][j].d) << "sample " << k << " joint " << j;
      ASSERT_EQ(actual.torques[k][j], expected.torques[k][j]) << "sample " << k << " joint " << j;
    }
  }
  const auto& g = expected.gains.back();
  EXPECT_NE(g[control::kLeftHip].alpha, g[control::kLeftKnee].alpha);
  EXPECT_EQ(g[control::kLeftHip].alpha, g[control::kRightHip].alpha);
  EXPECT_EQ(g[control::kLeftKnee].p, g[control::kRightKnee].p);

  // Without the features (all zero) the same snapshot commands other gains: the test can fail.
  SnapshotPolicyAgentConfig blind = config;
  blind.joint_features = {};
  SnapshotPolicyAgent without_identity(blind, sink);
  without_identity.set_policy(&policy, 0.0);
  const HualexCoreTrace wrong = hualex_core_trace(without_identity, 101);
  EXPECT_NE(wrong.gains.back()[control::kLeftHip].alpha, g[control::kLeftHip].alpha);

  blind.joint_features[1] = NAN;
  EXPECT_THROW(SnapshotPolicyAgent(blind, sink), std::invalid_argument);
}

// Per-kind learners: the hips' learner gets the hips' transitions only and the knees' the knees',
// each trains once per RL step.
TEST(ControllerCore, PerKindLearnersLearnOnlyFromTheirOwnJoints) {
  learning::DdpgConfig ac;
  ac.min_replay_size = 1;
  learning::DdpgAgent hips(ac), knees(ac);
  DdpgRlAgent hip_agent(hips, 1), knee_agent(knees, 1);
  JointRoutedRlAgent agent({&hip_agent, &knee_agent, &hip_agent, &knee_agent});
  EXPECT_EQ(run_hualex_core(agent).transitions_queued, 12u);  // 3 steps ended x 4 joints
  ASSERT_EQ(hips.loss_history().size(), 3u);  // one update per RL step, once per step
  ASSERT_EQ(knees.loss_history().size(), 3u);
  EXPECT_EQ(hips.loss_history().back().transitions_observed, 6);
  EXPECT_EQ(knees.loss_history().back().transitions_observed, 6);
  EXPECT_THROW(JointRoutedRlAgent({nullptr, nullptr, nullptr, nullptr}), std::invalid_argument);
}

TEST(ControllerCore, StepAllocatesNothing) {
  RecordingSink sink(4096);
  SnapshotPolicyAgent agent(SnapshotPolicyAgentConfig{}, sink);
  ControllerCore core(ControllerCoreConfig{}, rig_law(), &agent);
  auto policy = make_policy(5);
  agent.set_policy(&policy, 0.0);
  TruthInput truth;
  truth.valid = true;
  core.step(state_at(0), {}, truth, 0.0);
  exo::test::AllocationCounter allocations;  // operator new and malloc (Eigen)
  for (uint64_t k = 1; k < 2000; ++k)
    core.step(state_at(k, 0.001 * static_cast<double>(k)), {}, truth, 0.1);
  EXPECT_EQ(allocations.count(), 0);
  EXPECT_GT(core.counters().transitions_queued, 100u);
}

TEST(ControllerCore, RejectsBadConfig) {
  ControllerCoreConfig c;
  c.default_gains[2].alpha = 0.5;
  EXPECT_THROW(ControllerCore(c, rig_law(), nullptr), std::invalid_argument);
  EXPECT_THROW(ControllerCore(ControllerCoreConfig{}, nullptr, nullptr), std::invalid_argument);
  // The reward's weights: finite, >= 0, not both 0 (one check: the core, exo-controller's config
  // and exo-sim's experiments all call reward_weights_error).
  for (const auto& [k1, k2] : std::vector<std::pair<double, double>>{
           {0.0, 0.0}, {-1.0, 2.0}, {1.0, NAN}, {INFINITY, 2.0}}) {
    ControllerCoreConfig w;
    w.reward_k1 = k1;
    w.reward_k2 = k2;
    EXPECT_FALSE(reward_weights_error(k1, k2).empty()) << k1 << ", " << k2;
    EXPECT_THROW(ControllerCore(w, rig_law(), nullptr), std::invalid_argument) << k1 << ", " << k2;
  }
  EXPECT_NE(reward_weights_error(0.0, 0.0).find("both 0"), std::string::npos);
  EXPECT_TRUE(reward_weights_error(0.0, 2.0).empty());
  EXPECT_TRUE(reward_weights_error(1.0, 0.0).empty());
  EXPECT_TRUE(
      are_paper_reward_weights(ControllerCoreConfig{}.reward_k1, ControllerCoreConfig{}.reward_k2));
  EXPECT_EQ(reward_weights_text(1.0, 0.002), "reward -(1 e^2 + 0.002 e'^2)");
  RecordingSink sink(1);
  SnapshotPolicyAgentConfig ac;
  ac.action_high[1] = ac.action_low[1];
  EXPECT_THROW(SnapshotPolicyAgent(ac, sink), std::invalid_argument);
}
