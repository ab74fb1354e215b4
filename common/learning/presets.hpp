#pragma once
// The actor-critic settings per plant, shared by the in-process experiments (Table B1 on the
// 1-DOF rig, Table C1 on HUALEX) and the distributed learner and controller, so the cluster learns
// with exactly what the tables were measured with. The derivations are next to each setting in
// presets.cpp.
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "joints/hualex_joints.hpp"
#include "learning/ddpg_agent.hpp"

namespace exo::learning {

// Actor-critic updates per 10 ms RL step. 1-DOF: one transition per step, 4 updates (Table B1).
// HUALEX: four transitions per step (one per joint, one shared agent); measured on table-c1's
// sequence with the correlated exploration below: with 1 update pilot A's slope/stairs and C's
// flat/slope ended worse than the fixed gains, with 2 they ended better on most joints, with 4
// pilot C ended 1.3-2.8x worse than the fixed gains everywhere (the policy chased the newest
// transitions).
inline constexpr int kOneDofUpdatesPerRlStep = 4;
inline constexpr int kHualexUpdatesPerRlStep = 2;

// The 1-DOF rig (J 0.3 kg m^2, B 4 N m s/rad, m g l 9.8 N m, cuff 120 N m/rad and 3 N m s/rad).
DdpgConfig one_dof_ddpg_config(std::uint64_t seed = 1);

// What a HUALEX actor-critic sees of a joint. kJointIdentity, the default: the joint's state
// (theta, theta', theta'') and its identity feature (hualex_joint_features(): -1 for a hip, +1 for
// a knee) as a fourth state, so the one policy of the four joints can choose differently for hips
// and knees. kShared: the joint's state alone (all joints look alike to the policy). Joint
// identity measured better on Table C1 (README, "Which learner"); `exo-sim experiment table-c1
// --learners shared` still runs the other.
enum class HualexLearnerState { kJointIdentity, kShared };

// HUALEX: state scales of walking hip/knee motion, gain bounds; the rest is the library default.
DdpgConfig hualex_ddpg_config(std::uint64_t seed = 1,
                              HualexLearnerState state = HualexLearnerState::kJointIdentity);

// A joint's identity feature by joint index (the order of joints/hualex_joints.hpp and every
// message), appended to the joint's state by a 4-state learner and by the policy it publishes.
using JointFeatures = std::array<double, joints::kHualexJointCount>;
inline constexpr double kHipFeature = -1.0;
inline constexpr double kKneeFeature = 1.0;
JointFeatures hualex_joint_features();

// "1dof" or "hualex"; throws std::invalid_argument otherwise. HUALEX's is hualex_ddpg_config()'s
// default (4 states: joint identity); the rig's has 3 (one joint).
DdpgConfig ddpg_preset(const std::string& plant, std::uint64_t seed);
// The features the plant's preset learner appends: HUALEX's; zeros for the rig (its 3-state
// learner does not use them).
JointFeatures joint_features(const std::string& plant);
int updates_per_rl_step(const std::string& plant);
// Training updates per second that match the experiments' updates per 10 ms RL step.
double learner_updates_per_second(const std::string& plant);

// One "field=value" change of a preset's scalar settings, for experiments that sweep it
// (`exo-sim experiment table-c1 --learner-set`). The fields are named as exo-learner's keys where
// it has one (discount, target_mix, actor_learning_rate, critic_learning_rate, alpha_max, p_max,
// d_max, batch_size); the others after DdpgConfig's members, the state scales as
// state_scale_theta / state_scale_theta_dot / state_scale_theta_ddot. Returns the field's name.
// Throws std::invalid_argument naming the assignment: no '=', an unknown field (listing the known
// ones), a value that is not a finite number (an integer for batch_size and min_replay_size), or
// a config the change makes invalid (DdpgConfig::validate()'s message).
std::string apply_ddpg_setting(DdpgConfig& config, const std::string& assignment);
// The same for a field and a value already parsed (exo-learner's keys): throws as above for an
// unknown field, a value that is not finite or not whole where it must be, or an invalid config.
void apply_ddpg_setting(DdpgConfig& config, const std::string& field, double value);
// The fields apply_ddpg_setting() knows, in a fixed order.
std::vector<std::string> ddpg_setting_names();
// The same as one line, "a, b, c" (for --help and error messages).
std::string ddpg_setting_list();
// The settings whose value in `config` differs from the one in `preset`, as (field, value), in
// ddpg_setting_names()' order: what a learner changed from its preset, for its logs and a run's
// summary. Empty: none.
std::vector<std::pair<std::string, double>> ddpg_setting_changes(const DdpgConfig& preset,
                                                                 const DdpgConfig& config);
// The same as one line, "field=value field=value" (values as ddpg_setting_text prints them), or
// "none": what apply_ddpg_setting reads back, one assignment per word.
std::string ddpg_setting_changes_text(const DdpgConfig& preset, const DdpgConfig& config);
// A setting's value as the texts above and apply_ddpg_setting()'s messages print it (%g).
std::string ddpg_setting_text(double value);

}  // namespace exo::learning
