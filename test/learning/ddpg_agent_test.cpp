#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <stdexcept>
#include <vector>

#include "gradient_check.hpp"
#include "learning/byte_codec.hpp"
#include "learning/ddpg_agent.hpp"
#include "learning/ddpg_losses.hpp"
#include "learning/policy_snapshot.hpp"
#include "support/allocation_counter.hpp"

namespace exo::learning {
namespace {

using exo::test::AllocationCounter;
using test::central_difference_gradient;
using test::max_relative_error;

Mlp random_network(std::vector<int> sizes, Activation activation, DeterministicRng& rng) {
  Mlp network(std::move(sizes), activation);
  network.initialise(rng, 0.8);
  for (Eigen::Index i = 0; i < network.parameter_count(); ++i) {
    if (network.parameters()[i] == 0.0) network.mutable_parameters()[i] = rng.uniform(-0.2, 0.2);
  }
  return network;
}

ReplayBatch random_batch(DeterministicRng& rng, Eigen::Index batch_size) {
  ReplayBatch batch(3, 3, batch_size);
  for (Eigen::Index i = 0; i < batch.states.size(); ++i) batch.states.data()[i] = rng.uniform(-1.5, 1.5);
  for (Eigen::Index i = 0; i < batch.actions.size(); ++i) batch.actions.data()[i] = rng.uniform(-0.9, 0.9);
  for (Eigen::Index i = 0; i < batch.rewards.size(); ++i) batch.rewards[i] = rng.uniform(-2.0, 0.0);
  for (Eigen::Index i = 0; i < batch.next_states.size(); ++i) batch.next_states.data()[i] = rng.uniform(-1.5, 1.5);
  return batch;
}

// An actor, a critic, a batch and their workspace from one seed (drawn in this order).
struct ActorGradientSetup {
  ActorGradientSetup(std::uint64_t seed, Activation activation)
      : rng(seed),
        actor(random_network({3, 16, 16, 3}, activation, rng)),
        critic(random_network({6, 16, 16, 1}, activation, rng)),
        batch(random_batch(rng, 8)),
        workspace(actor, critic, 8) {}
  DeterministicRng rng;
  Mlp actor;
  const Mlp critic;
  const ReplayBatch batch;
  DdpgLossWorkspace workspace;
};

class DdpgGradientTest : public ::testing::TestWithParam<Activation> {};

TEST_P(DdpgGradientTest, CriticTdLossGradientMatchesCentralDifferences) {
  DeterministicRng rng(11);
  const Mlp actor = random_network({3, 16, 16, 3}, GetParam(), rng);
  Mlp critic = random_network({6, 16, 16, 1}, GetParam(), rng);
  const Mlp target_actor = random_network({3, 16, 16, 3}, GetParam(), rng);
  const Mlp target_critic = random_network({6, 16, 16, 1}, GetParam(), rng);
  const ReplayBatch batch = random_batch(rng, 8);
  DdpgLossWorkspace workspace(actor, critic, 8);

  Eigen::VectorXd analytic;
  critic_loss_and_gradient(critic, target_actor, target_critic, batch, 0.9, workspace, &analytic);
  Eigen::VectorXd parameters = critic.parameters();
  const Eigen::VectorXd numeric = central_difference_gradient(parameters, [&]() {
    critic.set_parameters(parameters);
    return critic_loss_and_gradient(critic, target_actor, target_critic, batch, 0.9, workspace, nullptr);
  });
  EXPECT_LT(max_relative_error(analytic, numeric), 1e-5);
  EXPECT_GT(analytic.norm(), 1e-3);  // a vacuous all-zero gradient would pass trivially
}

TEST_P(DdpgGradientTest, ActorLossGradientThroughCriticAndSquashMatchesCentralDifferences) {
  ActorGradientSetup setup(12, GetParam());
  auto& [rng, actor, critic, batch, workspace] = setup;
  const double penalty = 0.05;

  Eigen::VectorXd analytic;
  actor_loss_and_gradient(actor, critic, batch.states, penalty, workspace, &analytic);
  Eigen::VectorXd parameters = actor.parameters();
  const Eigen::VectorXd numeric = central_difference_gradient(parameters, [&]() {
    actor.set_parameters(parameters);
    return actor_loss_and_gradient(actor, critic, batch.states, penalty, workspace, nullptr);
  });
  EXPECT_LT(max_relative_error(analytic, numeric), 1e-5);
  EXPECT_GT(analytic.norm(), 1e-3);
}

TEST_P(DdpgGradientTest, ActionSmoothnessGradientMatchesCentralDifferencesAndAdds) {
  ActorGradientSetup setup(13, GetParam());
  auto& [rng, actor, critic, batch, workspace] = setup;
  const double weight = 0.7;

  Eigen::VectorXd analytic = Eigen::VectorXd::Zero(actor.parameter_count());
  const double loss = action_smoothness_loss_and_gradient(actor, batch.states, batch.next_states, weight, workspace, &analytic);
  EXPECT_GT(loss, 0.0);
  Eigen::VectorXd parameters = actor.parameters();
  const Eigen::VectorXd numeric = central_difference_gradient(parameters, [&]() {
    actor.set_parameters(parameters);
    return action_smoothness_loss_and_gradient(actor, batch.states, batch.next_states, weight, workspace, nullptr);
  });
  EXPECT_LT(max_relative_error(analytic, numeric), 1e-5);
  EXPECT_GT(analytic.norm(), 1e-3);

  // It adds to what is already there (so it composes with the actor loss's gradient).
  actor.set_parameters(parameters);  // the finite differences left the last parameter perturbed
  Eigen::VectorXd offset = Eigen::VectorXd::Constant(actor.parameter_count(), 0.25);
  action_smoothness_loss_and_gradient(actor, batch.states, batch.next_states, weight, workspace, &offset);
  EXPECT_LT((offset - analytic - Eigen::VectorXd::Constant(actor.parameter_count(), 0.25)).cwiseAbs().maxCoeff(), 1e-12);
  // Identical consecutive states cost nothing.
  EXPECT_EQ(action_smoothness_loss_and_gradient(actor, batch.states, batch.states, weight, workspace, nullptr), 0.0);
}

TEST_P(DdpgGradientTest, FeasibilityGradientMatchesCentralDifferencesAndVanishesInsideTheSet) {
  ActorGradientSetup setup(14, GetParam());
  auto& [rng, actor, critic, batch, workspace] = setup;
  const ActionScaling scaling((Eigen::VectorXd(3) << 1.0, 0.0, 0.0).finished(),
                              (Eigen::VectorXd(3) << 10.0, 100.0, 10.0).finished());
  // A projection that caps alpha at 4 and P at 30 (a box, for the test; the controller's is its
  // stability projection).
  const ActionProjector cap = [](Eigen::Ref<Eigen::VectorXd> a) {
    a(0) = std::min(a(0), 4.0);
    a(1) = std::min(a(1), 30.0);
  };
  const double weight = 0.7;
  Eigen::VectorXd analytic = Eigen::VectorXd::Zero(actor.parameter_count());
  const double loss = feasibility_loss_and_gradient(actor, batch.states, scaling, cap, weight,
                                                    workspace, &analytic);
  // The loss is weight x the mean squared unit distance to the capped action, by hand.
  double expected = 0.0;
  workspace.actor.input() = batch.states;
  actor.forward(workspace.actor);
  for (Eigen::Index j = 0; j < batch.states.cols(); ++j) {
    const Eigen::VectorXd unit = workspace.actor.output().col(j).array().tanh();
    Eigen::VectorXd raw(3), capped_unit(3);
    scaling.unit_to_action(unit, raw);
    cap(raw);
    scaling.action_to_unit(raw, capped_unit);
    expected += weight * (unit - capped_unit).squaredNorm() / 8.0;
  }
  EXPECT_NEAR(loss, expected, 1e-12);
  ASSERT_GT(loss, 0.0);  // the random actor chooses some alpha > 4 or P > 30
  Eigen::VectorXd parameters = actor.parameters();
  const Eigen::VectorXd numeric = central_difference_gradient(parameters, [&]() {
    actor.set_parameters(parameters);
    return feasibility_loss_and_gradient(actor, batch.states, scaling, cap, weight, workspace,
                                         nullptr);
  });
  EXPECT_LT(max_relative_error(analytic, numeric), 1e-5);
  EXPECT_GT(analytic.norm(), 1e-3);
  // Where every action runs as chosen the term is zero and adds nothing.
  actor.set_parameters(parameters);
  const ActionProjector identity = [](Eigen::Ref<Eigen::VectorXd>) {};
  Eigen::VectorXd untouched = Eigen::VectorXd::Constant(actor.parameter_count(), 0.25);
  EXPECT_EQ(feasibility_loss_and_gradient(actor, batch.states, scaling, identity, weight, workspace,
                                          &untouched),
            0.0);
  EXPECT_EQ((untouched.array() - 0.25).abs().maxCoeff(), 0.0);
  EXPECT_THROW(feasibility_loss_and_gradient(actor, batch.states, scaling, ActionProjector{},
                                             weight, workspace, nullptr),
               std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(BothActivations, DdpgGradientTest, ::testing::Values(Activation::kTanh, Activation::kRelu));

// A contextual bandit in the exoskeleton's own shapes: s is drawn uniformly from the state box,
// the best action is a known smooth function of s, the reward is the negative normalised squared
// distance to it, and the next state is independent of the action. With discount 0.9 the optimal
// Q(s, a) = r(s, a) + const, so the greedy policy must approach a*(s).
struct ContextualBandit {
  DdpgConfig config;

  Eigen::Vector3d optimal_action(const Eigen::Vector3d& state) const {
    const Eigen::Vector3d normalised = state.cwiseQuotient(config.state_scale);
    Eigen::Vector3d unit(0.6 * std::tanh(normalised[0] + 0.5 * normalised[1]), -0.5 * normalised[2] + 0.2,
                         0.4 * normalised[0] * normalised[1]);
    return config.action_low + (0.5 * (unit.array() + 1.0) * (config.action_high - config.action_low).array()).matrix();
  }

  double reward(const Eigen::Vector3d& state, const Eigen::Vector3d& action) const {
    const Eigen::Vector3d error = (action - optimal_action(state)).cwiseQuotient(config.action_high - config.action_low);
    return -4.0 * error.squaredNorm();
  }

  Eigen::Vector3d draw_state(DeterministicRng& rng) const {
    return Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)).cwiseProduct(config.state_scale);
  }

  // Mean normalised distance of a policy to the optimum on fixed evaluation states.
  template <typename PolicyFunction>
  double mean_error(PolicyFunction&& policy, DeterministicRng& rng, int states) const {
    double total = 0.0;
    for (int i = 0; i < states; ++i) {
      const Eigen::Vector3d state = draw_state(rng);
      total += (policy(state) - optimal_action(state)).cwiseQuotient(config.action_high - config.action_low).norm();
    }
    return total / states;
  }
};

TEST(DdpgAgent, LearnsTheOptimalActionOfAContextualBandit) {
  ContextualBandit bandit;
  bandit.config.seed = 3;
  bandit.config.exploration_decay_steps = 1500;
  DdpgAgent agent(bandit.config);
  DeterministicRng environment(99);
  Eigen::Vector3d state = bandit.draw_state(environment);
  for (int step = 0; step < 4000; ++step) {
    const Eigen::Vector3d action = agent.act(state, true);
    const Eigen::Vector3d next_state = bandit.draw_state(environment);
    agent.observe(state, action, bandit.reward(state, action), next_state);
    agent.train(1);
    state = next_state;
  }
  DeterministicRng evaluation(5), random_actions(6);
  const double learned_error =
      bandit.mean_error([&](const Eigen::Vector3d& s) { return Eigen::Vector3d(agent.act(s, false)); }, evaluation, 500);
  DeterministicRng evaluation_again(5);
  const double random_error = bandit.mean_error(
      [&](const Eigen::Vector3d&) {
        return Eigen::Vector3d(random_actions.uniform(1, 10), random_actions.uniform(0, 100), random_actions.uniform(0, 10));
      },
      evaluation_again, 500);
  std::cout << "bandit: learned policy error " << learned_error << ", random policy error " << random_error << "\n";
  EXPECT_LT(learned_error, 0.1);
  EXPECT_LT(learned_error, 0.25 * random_error);
  ASSERT_FALSE(agent.loss_history().empty());
  EXPECT_EQ(agent.loss_history().back().update_index, agent.update_count());
  // The critic learned the reward scale: its loss fell well below its early level.
  const double early = agent.loss_history()[10].critic_loss;
  const double late = agent.loss_history().back().critic_loss;
  EXPECT_LT(late, early);
}

DdpgAgent run_agent(const DdpgConfig& config, int steps) {
  DdpgAgent agent(config);
  DeterministicRng environment(1);
  Eigen::VectorXd state = Eigen::VectorXd::Zero(3);
  for (int step = 0; step < steps; ++step) {
    const Eigen::VectorXd action = agent.act(state, true);
    Eigen::VectorXd next_state(3);
    next_state << environment.uniform(-0.5, 0.5), environment.uniform(-3, 3), environment.uniform(-20, 20);
    agent.observe(state, action, -std::pow(action[0] - 5.0, 2), next_state);
    agent.train(2);
    state = next_state;
  }
  return agent;
}

TEST(DdpgAgent, SeededRunsAreBitIdentical) {
  DdpgConfig config;
  config.seed = 17;
  const DdpgAgent first = run_agent(config, 300);
  const DdpgAgent second = run_agent(config, 300);
  EXPECT_GT(first.update_count(), 400);
  EXPECT_EQ(first.actor().parameters(), second.actor().parameters());
  EXPECT_EQ(first.critic().parameters(), second.critic().parameters());
  EXPECT_EQ(first.target_actor().parameters(), second.target_actor().parameters());
  EXPECT_EQ(first.snapshot(), second.snapshot());
  config.seed = 18;
  const DdpgAgent other = run_agent(config, 300);
  EXPECT_NE(first.actor().parameters(), other.actor().parameters());
}

// The frozen-actor control run (no updates) explores with exactly the noise of the learning run
// of the same seed: the noise has its own random stream, training draws only from the other.
TEST(DdpgAgent, TheExplorationNoiseIsTheSameWithOrWithoutTraining) {
  DdpgConfig config;
  config.seed = 23;
  config.exploration_std_initial = 0.1;  // small: rarely clipped, so action - greedy is the noise
  config.min_replay_size = 8;
  DdpgAgent learning(config), frozen(config);
  DeterministicRng environment(2);
  Eigen::VectorXd state = Eigen::VectorXd::Zero(3);
  const Eigen::VectorXd middle = 0.5 * (config.action_low + config.action_high);
  double largest_gap = 0.0;
  int compared = 0;
  for (int step = 0; step < 400; ++step) {
    const auto clips = learning.exploration_clip_count() + frozen.exploration_clip_count();
    const Eigen::VectorXd learning_noise = learning.act(state, true) - learning.act(state, false);
    const Eigen::VectorXd frozen_noise = frozen.act(state, true) - frozen.act(state, false);
    // A draw clipped at the action box is not the noise any more: compare the others.
    if (learning.exploration_clip_count() + frozen.exploration_clip_count() == clips) {
      largest_gap = std::max(largest_gap, (learning_noise - frozen_noise).cwiseAbs().maxCoeff());
      ++compared;
    }
    Eigen::VectorXd next_state(3);
    next_state << environment.uniform(-0.5, 0.5), environment.uniform(-3, 3),
        environment.uniform(-20, 20);
    // Rewarded for the middle of the box, so the greedy actions stay inside it.
    const Eigen::VectorXd action = learning.act(state, false);
    learning.observe(state, action,
                     -(action - middle).cwiseQuotient(config.action_high - config.action_low)
                          .squaredNorm(),
                     next_state);
    learning.train(2);
    state = next_state;
  }
  ASSERT_GT(learning.update_count(), 700);
  EXPECT_EQ(frozen.update_count(), 0);
  EXPECT_NE(learning.actor().parameters(), frozen.actor().parameters());
  EXPECT_GT(compared, 200);  // of 400 (282 with this seed): enough unclipped draws to compare
  EXPECT_LT(largest_gap, 1e-9);  // the action scaling's rounding, nothing more
}

TEST(DdpgAgent, TargetsFollowTheConfiguredSoftUpdate) {
  // One update with target_mix = m must leave target = m * online + (1 - m) * initial, where the
  // initial target equals the initial online network.
  DdpgConfig config;
  config.target_mix = 0.9;
  config.min_replay_size = 1;
  config.batch_size = 4;
  DdpgAgent agent(config);
  const Eigen::VectorXd initial_actor = agent.actor().parameters();
  EXPECT_EQ(agent.target_actor().parameters(), initial_actor);
  agent.observe(Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Vector3d(2, 10, 1), -1.0, Eigen::Vector3d(0.2, 0.1, 0.0));
  ASSERT_EQ(agent.train(1).updates_performed, 1);
  const Eigen::VectorXd expected = 0.9 * agent.actor().parameters() + 0.1 * initial_actor;
  EXPECT_LT((agent.target_actor().parameters() - expected).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_NE(agent.target_actor().parameters(), agent.actor().parameters());
}

// TD3's delayed policy updates: with actor_update_interval k the critic steps on every update,
// the actor and both targets on updates 0, k, 2k, ... only; every update's losses are recorded.
TEST(DdpgAgent, DelayedPolicyUpdatesStepTheActorAndTargetsOnEveryKthUpdateOnly) {
  DdpgConfig config;
  config.actor_update_interval = 3;
  config.min_replay_size = 4;
  config.batch_size = 4;
  DdpgAgent agent(config);
  DeterministicRng environment(4);
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d state(environment.uniform(-0.5, 0.5), environment.uniform(-3, 3),
                                environment.uniform(-20, 20));
    agent.observe(state, agent.act(state, true), environment.uniform(-1, 0), state);
  }
  for (int update = 0; update < 7; ++update) {
    const Eigen::VectorXd actor = agent.actor().parameters(), critic = agent.critic().parameters();
    const Eigen::VectorXd target_actor = agent.target_actor().parameters();
    const Eigen::VectorXd target_critic = agent.target_critic().parameters();
    ASSERT_EQ(agent.train(1).updates_performed, 1);
    const bool actor_step = update % 3 == 0;
    EXPECT_NE(agent.critic().parameters(), critic) << "update " << update;
    EXPECT_EQ(agent.actor().parameters() != actor, actor_step) << "update " << update;
    EXPECT_EQ(agent.target_actor().parameters() != target_actor, actor_step) << "update " << update;
    EXPECT_EQ(agent.target_critic().parameters() != target_critic, actor_step)
        << "update " << update;
  }
  ASSERT_EQ(agent.loss_history().size(), 7u);
  for (const LossRecord& record : agent.loss_history())
    EXPECT_TRUE(std::isfinite(record.actor_loss));
}

// The actor's step size decays with its own steps (not the critic's updates) towards the final
// rate, and a checkpoint resumes the schedule where it was.
TEST(DdpgAgent, TheActorLearningRateDecaysWithItsStepsAndResumesFromACheckpoint) {
  DdpgConfig config;
  config.actor_learning_rate = 1e-3;
  config.actor_learning_rate_final = 1e-4;
  config.actor_learning_rate_decay_steps = 50;
  config.actor_update_interval = 2;
  const auto expected = [&](double steps_before) {
    return 1e-4 + (1e-3 - 1e-4) * std::exp(-steps_before / 50.0);
  };
  DdpgAgent agent = run_agent(config, 120);  // 2 updates per step once the replay holds 64
  ASSERT_GT(agent.update_count(), 100);
  EXPECT_EQ(agent.actor_step_count(), (agent.update_count() + 1) / 2);
  EXPECT_NEAR(agent.actor_learning_rate_now(), expected(agent.actor_step_count() - 1), 1e-15);
  EXPECT_LT(agent.actor_learning_rate_now(), 0.6e-3);
  DdpgAgent resumed(config);
  resumed.load_checkpoint(agent.save_checkpoint(true));
  agent.train(2);
  resumed.train(2);
  EXPECT_EQ(resumed.actor_learning_rate_now(), agent.actor_learning_rate_now());
  EXPECT_EQ(resumed.actor().parameters(), agent.actor().parameters());
  // Constant without a decay: the configured rate after any number of steps.
  const DdpgAgent constant = run_agent(DdpgConfig{}, 120);
  EXPECT_EQ(constant.actor_learning_rate_now(), DdpgConfig{}.actor_learning_rate);
  config.actor_learning_rate_final = 2e-3;  // above the initial rate
  EXPECT_THROW(config.validate(), std::invalid_argument);
  config.actor_learning_rate_final = 1e-4;
  config.actor_learning_rate_decay_steps = -1;
  EXPECT_THROW(config.validate(), std::invalid_argument);
}

// Huber's TD loss: each TD error d counts d^2 within +-delta and 2 delta |d| - delta^2 beyond
// (computed here from the squared loss's own TD errors); a delta above every |d| is the squared
// loss (its gradient bit for bit); the gradient matches central differences with errors on both
// sides of the band.
TEST(DdpgLosses, HuberTdLossIsQuadraticInsideTheBandLinearOutsideAndItsGradientChecks) {
  DeterministicRng rng(31);
  const Mlp actor = random_network({3, 16, 16, 3}, Activation::kTanh, rng);
  Mlp critic = random_network({6, 16, 16, 1}, Activation::kTanh, rng);
  const Mlp target_critic = random_network({6, 16, 16, 1}, Activation::kTanh, rng);
  const ReplayBatch batch = random_batch(rng, 8);
  DdpgLossWorkspace workspace(actor, critic, 8);
  Eigen::VectorXd squared_gradient;
  const double squared = critic_loss_and_gradient(critic, actor, target_critic, batch, 0.9,
                                                  workspace, &squared_gradient);
  const Eigen::VectorXd errors =
      (workspace.critic.output().row(0).transpose() - workspace.td_targets).eval();
  const double largest = errors.cwiseAbs().maxCoeff();
  const double smallest = errors.cwiseAbs().minCoeff();
  ASSERT_GT(largest, 2.0 * smallest);  // a band between them splits the batch

  Eigen::VectorXd wide_gradient;
  // (the same sum of squares, added in another order than Eigen's squaredNorm)
  EXPECT_DOUBLE_EQ(critic_loss_and_gradient(critic, actor, target_critic, batch, 0.9, workspace,
                                            &wide_gradient, nullptr, 2.0 * largest),
                   squared);
  EXPECT_EQ(wide_gradient, squared_gradient);

  const double delta = 0.5 * (largest + smallest);
  double expected = 0.0;
  int outside = 0;
  for (Eigen::Index i = 0; i < errors.size(); ++i) {
    const double a = std::abs(errors[i]);
    expected += a <= delta ? a * a : 2.0 * delta * a - delta * delta;
    outside += a > delta;
  }
  expected /= 8.0;
  ASSERT_GT(outside, 0);
  ASSERT_LT(outside, 8);
  Eigen::VectorXd analytic;
  const double huber = critic_loss_and_gradient(critic, actor, target_critic, batch, 0.9, workspace,
                                                &analytic, nullptr, delta);
  EXPECT_NEAR(huber, expected, 1e-12 * expected);
  EXPECT_LT(huber, squared);
  Eigen::VectorXd parameters = critic.parameters();
  const Eigen::VectorXd numeric = central_difference_gradient(parameters, [&]() {
    critic.set_parameters(parameters);
    return critic_loss_and_gradient(critic, actor, target_critic, batch, 0.9, workspace, nullptr,
                                    nullptr, delta);
  });
  EXPECT_LT(max_relative_error(analytic, numeric), 1e-5);
  EXPECT_GT((analytic - squared_gradient).norm(), 1e-6);
}

// Target policy smoothing: the target action is clip(tanh(mu'(s')) + noise, -1, 1); no noise
// (nullptr or zeros) is the plain TD target.
TEST(DdpgLosses, TargetPolicyNoiseShiftsTheTargetActionAndIsClippedToTheBox) {
  DeterministicRng rng(21);
  const Mlp actor = random_network({3, 16, 16, 3}, Activation::kTanh, rng);
  const Mlp critic = random_network({6, 16, 16, 1}, Activation::kTanh, rng);
  const ReplayBatch batch = random_batch(rng, 8);
  DdpgLossWorkspace workspace(actor, critic, 8);
  const double plain =
      critic_loss_and_gradient(critic, actor, critic, batch, 0.9, workspace, nullptr);
  const Eigen::MatrixXd target_action = workspace.target_critic.input().bottomRows(3);
  const Eigen::MatrixXd zeros = Eigen::MatrixXd::Zero(3, 8);
  EXPECT_EQ(critic_loss_and_gradient(critic, actor, critic, batch, 0.9, workspace, nullptr, &zeros),
            plain);
  Eigen::MatrixXd noise(3, 8);
  for (Eigen::Index i = 0; i < noise.size(); ++i) noise.data()[i] = rng.uniform(-0.3, 0.3);
  noise(0, 0) = 5.0;  // far outside: the noisy action stops at the box
  noise(1, 0) = -5.0;
  const double smoothed =
      critic_loss_and_gradient(critic, actor, critic, batch, 0.9, workspace, nullptr, &noise);
  EXPECT_NE(smoothed, plain);
  const Eigen::MatrixXd expected = (target_action + noise).cwiseMax(-1.0).cwiseMin(1.0);
  EXPECT_EQ(Eigen::MatrixXd(workspace.target_critic.input().bottomRows(3)), expected);
  EXPECT_EQ(workspace.target_critic.input()(3, 0), 1.0);  // rows 0-2 are the next state
  EXPECT_EQ(workspace.target_critic.input()(4, 0), -1.0);
  const Eigen::MatrixXd wrong = Eigen::MatrixXd::Zero(3, 7);
  EXPECT_THROW(
      critic_loss_and_gradient(critic, actor, critic, batch, 0.9, workspace, nullptr, &wrong),
      std::invalid_argument);
}

// Smoothing draws from the training stream: a seeded run is repeatable, differs from the plain
// one, and explores with the same noise (the frozen-actor control's draws are unchanged).
TEST(DdpgAgent, TargetPolicySmoothingIsSeededAndLeavesTheExplorationNoiseAlone) {
  DdpgConfig plain;
  plain.seed = 17;
  DdpgConfig smoothed = plain;
  smoothed.target_policy_noise = 0.2;
  smoothed.target_noise_clip = 0.5;
  const DdpgAgent a = run_agent(smoothed, 200), b = run_agent(smoothed, 200);
  const DdpgAgent p = run_agent(plain, 200);
  EXPECT_EQ(a.critic().parameters(), b.critic().parameters());
  EXPECT_EQ(a.actor().parameters(), b.actor().parameters());
  EXPECT_NE(a.critic().parameters(), p.critic().parameters());
  DdpgAgent fresh_plain(plain), fresh_smoothed(smoothed);
  const Eigen::Vector3d state(0.1, -0.2, 3.0);
  for (int i = 0; i < 50; ++i)
    EXPECT_EQ(fresh_plain.act(state, true), fresh_smoothed.act(state, true));
}

TEST(DdpgAgent, ActionsStayWithinBoundsAndExplorationDecays) {
  DdpgConfig config;
  config.exploration_std_initial = 2.0;  // large, so clipping at the bounds happens
  config.exploration_correlation = 0.8;
  DdpgAgent agent(config);
  const double initial_std = agent.exploration_std();
  for (int i = 0; i < 3000; ++i) {
    const Eigen::VectorXd action = agent.act(Eigen::Vector3d(0.1 * i, -0.3, 4.0), true);
    ASSERT_TRUE(((action.array() >= config.action_low.array()) && (action.array() <= config.action_high.array())).all());
    ASSERT_GE(action[0], 1.0);
  }
  EXPECT_GT(agent.exploration_clip_count(), 0);
  EXPECT_NEAR(initial_std, 2.0, 1e-12);
  EXPECT_NEAR(agent.exploration_std(), 0.05 + 1.95 * std::exp(-1.5), 1e-12);
}

TEST(DdpgAgent, TrainWaitsForTheReplayBufferAndCountsClampedActions) {
  DdpgConfig config;
  config.min_replay_size = 10;
  DdpgAgent agent(config);
  for (int i = 0; i < 9; ++i) {
    agent.observe(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.5, 10, 1), -1.0, Eigen::Vector3d::Zero());
  }
  EXPECT_EQ(agent.train(5).updates_performed, 0);
  EXPECT_EQ(agent.observed_action_clamp_count(), 9);  // alpha 0.5 is below the bound 1
  agent.observe(Eigen::Vector3d::Zero(), Eigen::Vector3d(2, 10, 1), -1.0, Eigen::Vector3d::Zero());
  EXPECT_EQ(agent.train(5).updates_performed, 5);
  EXPECT_EQ(agent.loss_history().size(), 5U);
  EXPECT_EQ(agent.loss_history().front().transitions_observed, 10);
  const std::vector<LossSample> critic_series = agent.critic_loss_series(0.01);
  ASSERT_EQ(critic_series.size(), 5U);
  EXPECT_DOUBLE_EQ(critic_series.front().time_s, 0.1);
  EXPECT_EQ(critic_series.back().value, agent.loss_history().back().critic_loss);
  EXPECT_THROW(agent.observe(Eigen::Vector3d(NAN, 0, 0), Eigen::Vector3d(2, 10, 1), -1.0, Eigen::Vector3d::Zero()),
               std::invalid_argument);
}

TEST(DdpgAgent, ActAndObserveAllocateNothing) {
  DdpgAgent agent{DdpgConfig{}};
  Eigen::VectorXd state(3), action(3);
  state << 0.1, -0.4, 2.0;
  AllocationCounter counter;
  for (int i = 0; i < 100; ++i) {
    agent.act(state, true, action);
    agent.observe(state, action, -0.5, state);
    agent.act(state, false, action);
  }
  EXPECT_EQ(counter.count(), 0);
}

TEST(DdpgAgent, CheckpointRestoresTheRunExactly) {
  DdpgConfig config;
  config.seed = 4;
  DdpgAgent original = run_agent(config, 150);
  const std::vector<std::uint8_t> checkpoint = original.save_checkpoint();
  DdpgAgent restored{config};
  restored.load_checkpoint(checkpoint);
  EXPECT_EQ(restored.loss_history().size(), original.loss_history().size());

  // Continue both the same way: everything must stay bit-identical.
  for (int step = 0; step < 50; ++step) {
    const Eigen::Vector3d state(0.01 * step, 0.2, -1.0);
    const Eigen::VectorXd a = original.act(state, true);
    const Eigen::VectorXd b = restored.act(state, true);
    ASSERT_EQ(a, b);
    original.observe(state, a, -a.squaredNorm(), state);
    restored.observe(state, b, -b.squaredNorm(), state);
    original.train(1);
    restored.train(1);
  }
  EXPECT_EQ(original.actor().parameters(), restored.actor().parameters());
  EXPECT_EQ(original.critic().parameters(), restored.critic().parameters());
  EXPECT_EQ(original.save_checkpoint(), restored.save_checkpoint());

  // A checkpoint without the replay buffer is smaller and still restores the networks.
  const std::vector<std::uint8_t> light = original.save_checkpoint(false);
  EXPECT_LT(light.size(), checkpoint.size());
  DdpgAgent from_light{config};
  from_light.load_checkpoint(light);
  EXPECT_EQ(from_light.actor().parameters(), original.actor().parameters());
  EXPECT_EQ(from_light.replay().size(), 0);
}

// A learner's checkpoint written before the exploration noise had a random stream of its own
// (format version 1: one engine state, not two) still loads; its noise restarts from the seed.
TEST(DdpgAgent, AVersionOneCheckpointStillLoads) {
  DdpgConfig config;
  config.seed = 9;
  const DdpgAgent fresh(config);
  std::vector<std::uint8_t> bytes = fresh.save_checkpoint();
  // The two engine states: length-prefixed (u32, little endian) runs of digits and spaces.
  std::vector<std::size_t> states;
  for (std::size_t at = 0; at + 4 < bytes.size() && states.size() < 2;) {
    const std::uint32_t length = bytes[at] | bytes[at + 1] << 8 | bytes[at + 2] << 16 |
                                 static_cast<std::uint32_t>(bytes[at + 3]) << 24;
    const bool text = length > 1000 && at + 4 + length <= bytes.size() &&
                      std::all_of(bytes.begin() + at + 4, bytes.begin() + at + 4 + length,
                                  [](std::uint8_t c) { return c == ' ' || (c >= '0' && c <= '9'); });
    if (text) {
      states.push_back(at);
      at += 4 + length;
    } else {
      ++at;
    }
  }
  ASSERT_EQ(states.size(), 2U);
  const std::uint32_t second_length = bytes[states[1]] | bytes[states[1] + 1] << 8 |
                                      bytes[states[1] + 2] << 16 |
                                      static_cast<std::uint32_t>(bytes[states[1] + 3]) << 24;
  bytes.erase(bytes.begin() + states[1], bytes.begin() + states[1] + 4 + second_length);
  const auto with_version = [&bytes](std::uint8_t version) {
    std::vector<std::uint8_t> out = bytes;
    out[4] = version;  // u16 little endian, after the 4-byte magic
    out[5] = 0;
    out.resize(out.size() - 4);  // a valid checksum for it
    const std::uint32_t crc = exo::learning::crc32(out.data(), out.size());
    for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(crc >> (8 * i)));
    return out;
  };

  DdpgAgent loaded(config), reference(config);
  ASSERT_NO_THROW(loaded.load_checkpoint(with_version(1)));
  for (int step = 0; step < 20; ++step) {
    const Eigen::Vector3d state(0.02 * step, -0.1, 3.0);
    ASSERT_EQ(loaded.act(state, true), reference.act(state, true)) << step;
  }
  try {
    loaded.load_checkpoint(with_version(3));
    ADD_FAILURE() << "a version this build does not know must be refused";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("format version 3, this build reads 1 and 2"),
              std::string::npos)
        << e.what();
  }
}

TEST(DdpgAgent, CheckpointRejectsCorruptionAndOtherShapes) {
  DdpgConfig config;
  DdpgAgent agent = run_agent(config, 80);
  std::vector<std::uint8_t> checkpoint = agent.save_checkpoint();
  const Eigen::VectorXd before = agent.actor().parameters();

  std::vector<std::uint8_t> flipped = checkpoint;
  flipped[flipped.size() / 2] ^= 0x40U;
  EXPECT_THROW(agent.load_checkpoint(flipped), std::runtime_error);
  std::vector<std::uint8_t> truncated(checkpoint.begin(), checkpoint.begin() + 100);
  EXPECT_THROW(agent.load_checkpoint(truncated), std::runtime_error);
  EXPECT_EQ(agent.actor().parameters(), before);  // failed loads leave the agent untouched

  DdpgConfig wider = config;
  wider.actor_hidden_sizes = {48, 32};
  DdpgAgent other{wider};
  EXPECT_THROW(other.load_checkpoint(checkpoint), std::runtime_error);
  DdpgConfig other_bounds = config;
  other_bounds.action_high[1] = 150.0;
  DdpgAgent rebounded{other_bounds};
  EXPECT_THROW(rebounded.load_checkpoint(checkpoint), std::runtime_error);
}

// The feasibility term pulls an actor that the reward drives out of the set back in: the reward
// wants alpha 8, the "controller" runs at most alpha 4. Without the term the actor settles near
// 8 (the critic is told nothing about the cap here); with it, near the cap.
TEST(DdpgAgent, TheFeasibilityTermKeepsTheActorInsideTheProjection) {
  auto final_alpha = [](double weight) {
    DdpgConfig config;
    config.seed = 5;
    config.feasibility_weight = weight;
    DdpgAgent agent(config);
    if (weight > 0.0) {
      agent.set_action_projector([](Eigen::Ref<Eigen::VectorXd> a) { a(0) = std::min(a(0), 4.0); });
    }
    DeterministicRng environment(1);
    Eigen::VectorXd state = Eigen::VectorXd::Zero(3);
    for (int step = 0; step < 3000; ++step) {
      const Eigen::VectorXd action = agent.act(state, true);
      Eigen::VectorXd next_state(3);
      next_state << environment.uniform(-0.5, 0.5), environment.uniform(-3, 3),
          environment.uniform(-20, 20);
      agent.observe(state, action, -std::pow((action[0] - 8.0) / 9.0, 2), next_state);
      agent.train(1);
      state = next_state;
    }
    double alpha = 0.0;
    DeterministicRng probe(2);
    for (int i = 0; i < 50; ++i) {
      Eigen::VectorXd s(3);
      s << probe.uniform(-0.5, 0.5), probe.uniform(-3, 3), probe.uniform(-20, 20);
      alpha += agent.act(s, false)[0] / 50.0;
    }
    return alpha;
  };
  const double free = final_alpha(0.0), pulled = final_alpha(10.0);
  std::cout << "mean alpha: without the feasibility term " << free << ", with it " << pulled
            << "\n";
  EXPECT_GT(free, 6.5);
  EXPECT_LT(pulled, 5.0);

  DdpgConfig config;
  config.feasibility_weight = 1.0;
  DdpgAgent without_projector(config);
  EXPECT_THROW(without_projector.train(1), std::logic_error);
}

TEST(DdpgConfig, ValidationNamesTheBadField) {
  DdpgConfig config;
  config.target_mix = 0.0;
  try {
    config.validate();
    FAIL() << "target_mix = 0 was accepted";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("target_mix"), std::string::npos);
  }
  config = DdpgConfig{};
  config.action_low[0] = 12.0;  // above the upper bound 10
  EXPECT_THROW(DdpgAgent{config}, std::invalid_argument);
  config = DdpgConfig{};
  config.action_low[0] = 0.8;  // alpha < 1
  EXPECT_THROW(config.validate(), std::invalid_argument);
  config.first_action_is_alpha = false;
  EXPECT_NO_THROW(config.validate());
  config = DdpgConfig{};
  config.state_scale = Eigen::VectorXd::Ones(2);
  EXPECT_THROW(config.validate(), std::invalid_argument);
  config = DdpgConfig{};
  config.feasibility_weight = -1.0;
  EXPECT_THROW(config.validate(), std::invalid_argument);
  config = DdpgConfig{};
  config.actor_update_interval = 0;
  EXPECT_THROW(config.validate(), std::invalid_argument);
  config = DdpgConfig{};
  config.target_policy_noise = NAN;
  EXPECT_THROW(config.validate(), std::invalid_argument);
  config = DdpgConfig{};
  config.target_noise_clip = 0.0;
  EXPECT_THROW(config.validate(), std::invalid_argument);
  config = DdpgConfig{};
  config.critic_huber_delta = -0.5;
  EXPECT_THROW(config.validate(), std::invalid_argument);
  config.critic_huber_delta = INFINITY;
  EXPECT_THROW(config.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace exo::learning
