// Cost of one 1 kHz controller step (reported by `deploy/exo bench`, never asserted): the
// production ControllerCore with the law of each plant and the snapshot-policy agent the
// controller service runs, so every tenth step includes the actor's forward pass and the
// transition of the RL step that ended.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>

#include "controller/controller_core.hpp"
#include "controller/hualex_joint_controller.hpp"
#include "controller/rig_joint_controller.hpp"
#include "controller/snapshot_policy_agent.hpp"
#include "hualex/assets.hpp"
#include "learning/ddpg_agent.hpp"
#include "learning/policy_snapshot.hpp"
#include "learning/presets.hpp"

namespace exo::controller {
namespace {

constexpr double kPi = 3.141592653589793;
constexpr double kSamplePeriodS = 0.001;

// Accepts every transition and keeps none: the service's ring to its publisher thread never
// fills in a benchmark.
class DiscardingSink final : public TransitionSink {
 public:
  bool push(const TransitionRecord&) override { return true; }
};

// A gait at 1 Hz, the right leg half a stride behind, stance for the first 60 % of a stride.
GaitInput gait_at(double t) {
  GaitInput g;
  g.valid = true;
  for (int leg = 0; leg < 2; ++leg) {
    const double progress = std::fmod(t + 0.5 * leg, 1.0);
    g.phase[leg] = progress < 0.6 ? LegPhaseInput::kStance : LegPhaseInput::kSwing;
    g.progress[leg] = progress;
    g.progress_valid[leg] = true;
    g.cycle_frequency_hz[leg] = 1.0;
  }
  return g;
}

JointStateInput state_at(uint64_t k, int joints) {
  const double t = kSamplePeriodS * static_cast<double>(k);
  JointStateInput s;
  s.sample_index = k;
  s.joint_count = joints;
  for (int j = 0; j < joints; ++j) {
    const double w = 2 * kPi, phase = 0.7 * j;
    s.joints[j] = {0.4 * std::sin(w * t + phase), 0.4 * w * std::cos(w * t + phase),
                   -0.4 * w * w * std::sin(w * t + phase)};
  }
  return s;
}

void run_steps(benchmark::State& state, ControllerCore& core, SnapshotPolicyAgent& agent,
               int joints, const char* plant) {
  learning::DdpgAgent learner(learning::ddpg_preset(plant, 1));
  learning::Policy policy = learning::PolicySnapshot::decode(learner.snapshot());
  TruthInput truth;
  truth.valid = true;
  uint64_t k = 0;
  for (auto _ : state) {
    const double t = kSamplePeriodS * static_cast<double>(k);
    // The learner refreshes the policy every 100 ms or so; here every second keeps it fresh.
    if (k % 1000 == 0) agent.set_policy(&policy, t);
    const JointStateInput s = state_at(k, joints);
    truth.sample_index = k;
    for (int j = 0; j < joints; ++j) {
      truth.pilot_position[j] = s.joints[j].position + 0.01;
      truth.exo_position[j] = s.joints[j].position;
    }
    benchmark::DoNotOptimize(core.step(s, gait_at(t), truth, t));
    ++k;
  }
  state.counters["rl_steps"] = static_cast<double>(core.counters().rl_steps);
}

// HUALEX: four joints, phase-switched swing/stance models, DMP prediction, SAC + PD.
void BM_HualexControllerStep(benchmark::State& state) {
  static const hualex::HualexAssets assets = hualex::HualexAssets::load(hualex::find_deploy_dir());
  DiscardingSink sink;
  SnapshotPolicyAgentConfig config;  // the preset's 4-input policy sees each joint's identity
  config.joint_features = learning::joint_features("hualex");
  SnapshotPolicyAgent agent(config, sink);
  ControllerCore core(
      ControllerCoreConfig{},
      std::make_unique<HualexJointController>(assets, HualexJointControllerConfig{}), &agent);
  run_steps(state, core, agent, 4, "hualex");
}
BENCHMARK(BM_HualexControllerStep)->Unit(benchmark::kMicrosecond);

// The 1-DOF rig: one joint, the rig's identified model, the reference motion as prediction.
void BM_OneDofControllerStep(benchmark::State& state) {
  DiscardingSink sink;
  SnapshotPolicyAgent agent(SnapshotPolicyAgentConfig{}, sink);
  ControllerCore core(ControllerCoreConfig{},
                      std::make_unique<RigJointController>(control::MultiControllerConfig{},
                                                           rig::ReferenceMotionConfig{}),
                      &agent);
  run_steps(state, core, agent, 1, "1dof");
}
BENCHMARK(BM_OneDofControllerStep)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace exo::controller

BENCHMARK_MAIN();
