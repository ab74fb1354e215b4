// Timing of the learner's hot operations (reported, never asserted).
#include <benchmark/benchmark.h>

#include "learning/ddpg_agent.hpp"
#include "learning/policy_snapshot.hpp"

namespace exo::learning {
namespace {

DdpgAgent filled_agent(Activation activation) {
  DdpgConfig config;
  config.hidden_activation = activation;
  DdpgAgent agent(config);
  DeterministicRng environment(1);
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d state(environment.uniform(-0.5, 0.5), environment.uniform(-3, 3), environment.uniform(-20, 20));
    const Eigen::VectorXd action = agent.act(state, true);
    agent.observe(state, action, -state[0] * state[0], state);
  }
  return agent;
}

// One full DDPG update (batch 64, 2 x 32 hidden): sample, critic step, actor step, target update.
void BM_DdpgUpdate(benchmark::State& state) {
  DdpgAgent agent = filled_agent(state.range(0) == 0 ? Activation::kTanh : Activation::kRelu);
  for (auto _ : state) {
    benchmark::DoNotOptimize(agent.train(1));
  }
  state.SetLabel(state.range(0) == 0 ? "tanh" : "relu");
}
BENCHMARK(BM_DdpgUpdate)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_PolicyAct(benchmark::State& state) {
  DdpgAgent agent = filled_agent(Activation::kTanh);
  Policy policy = PolicySnapshot::decode(agent.snapshot());
  Eigen::Vector3d joint_state(0.1, 0.5, -3.0);
  for (auto _ : state) {
    benchmark::DoNotOptimize(policy.act(joint_state));
  }
}
BENCHMARK(BM_PolicyAct)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace exo::learning

BENCHMARK_MAIN();
