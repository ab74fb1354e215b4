#include "learning/presets.hpp"

#include <cmath>
#include <cstdlib>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <utility>

namespace exo::learning {

DdpgConfig one_dof_ddpg_config(std::uint64_t seed) {
  DdpgConfig c;
  // Action bounds. alpha in [1, 10]: 1 is no amplification, above ~10 the SAC term
  // (1 - 1/alpha) J^ theta_ddot_hat feeds the estimator's acceleration noise back into the joint.
  // The PD pulls the exo towards the DMP *prediction*, which misses the pilot by ~0.07 rad RMS
  // (3 % phase/amplitude variability of a 0.5 rad swing): every N m/rad of P costs P x 0.07 N m
  // of interaction torque that the cuff (120 N m/rad) must carry. P in [0, 30] keeps the PD
  // below a quarter of the cuff stiffness and D in [0, 3] at most the cuff's own damping; the
  // old [0, 100] x [0, 10] box let the PD overpower the cuff and put mid-range (P 50) deep in the
  // harmful region.
  c.action_low = (Eigen::VectorXd(3) << 1.0, 0.0, 0.0).finished();
  c.action_high = (Eigen::VectorXd(3) << 10.0, 30.0, 3.0).finished();
  // Reward scale: r = -(e^2 + 2 e'^2) per 10 ms is ~-0.04 at the mid-range start and ~-0.01
  // once tracking is good (e' ~ 0.07 rad/s dominates), so with discount 0.9 the returns are
  // r / (1 - 0.9) ~ -0.1 ... -0.4: tiny next to the critic's initial output noise, the fixed
  // gradient-clip norm and the actor's saturation penalty. x30 puts the TD targets at ~-3 ... -12
  // and the action-dependent part of Q (what the actor follows) at O(1).
  c.reward_scale = 30.0;
  // Temporal action smoothness (CAPS): the critic's dQ/da is noisy where the load is small and
  // the estimated theta_ddot jumps by a few rad/s^2 per step, which the bare DDPG actor turned
  // into gains jumping between the bounds every RL step. Weighted against the scaled Q, 30 keeps
  // the unit actions' step-to-step change at a few per cent unless the critic shows a real gain.
  c.action_smoothness_weight = 30.0;
  // The usual DDPG split: the critic learns faster than the policy it judges.
  c.critic_learning_rate = 1e-3;
  c.actor_learning_rate = 3e-4;
  // Exploration: an Ornstein-Uhlenbeck-like AR(1) with correlation 0.95 per 10 ms step (~0.2 s,
  // about the cuff/exo settling time): white noise changes the gains faster than the error
  // responds, so the reward of a step would reflect the previous steps' gains more than its own.
  // 0.5 of the half-range at the start, decaying over ~15 s to 0.02 (the score window is online
  // too, so the final noise is part of the score).
  c.exploration_std_initial = 0.5;
  c.exploration_std_final = 0.02;
  c.exploration_decay_steps = 1500.0;
  c.exploration_correlation = 0.95;
  // Warm-up: 1 s of transitions from the (mid-range) initial policy before the first update.
  c.min_replay_size = 100;
  c.seed = seed;
  return c;
}

DdpgConfig hualex_ddpg_config(std::uint64_t seed, HualexLearnerState state) {
  DdpgConfig c;
  // Walking: hip ~0.4 rad, 3 rad/s, 30 rad/s^2; knee ~0.6 rad, 6 rad/s, 60 rad/s^2. The joint
  // feature is already +-1.
  if (state == HualexLearnerState::kJointIdentity) {
    c.state_dim = 4;
    c.state_scale = (Eigen::VectorXd(4) << 0.6, 5.0, 50.0, 1.0).finished();
  } else {
    c.state_scale = (Eigen::VectorXd(3) << 0.6, 5.0, 50.0).finished();
  }
  // alpha in [1, 8]: the estimator's SAC stability margin (joint_state_estimator.hpp) holds to
  // ~16 on the rig. P in [0, 100]: the PD pulls the exo towards the DMP *prediction*, not the
  // pilot, so every N m/rad of P turns the prediction's miss into interaction torque the cuff
  // must carry; 100 is a ninth of the hip's cuff (900 N m/rad) and a sixth of the knee's (600).
  // The old bound, 200 (a quarter of the hip's cuff, for both joints), let the knees' gains run
  // to P 12-164 on the stairs (17-bit encoders), where the default P 20 tracked better. Measured
  // 2026-12-24, table-c1 over learner seeds 1, 51 and 101, 5 seeds each: with 200, 15 of 18 cells
  // better than the fixed gains on every set, the three stairs knees worse; with 100, 17, 18, 17.
  // D in [0, 8] as before.
  c.action_low = (Eigen::VectorXd(3) << 1.0, 0.0, 0.0).finished();
  c.action_high = (Eigen::VectorXd(3) << 8.0, 100.0, 8.0).finished();
  // Reward scale x10 (measured with the P bound of 100, the same three seed sets: x1 17 / 18 / 17
  // cells, x10 18 / 18 / 17; the mean nMSE of the four joints 7-14 % lower and the RMS interaction
  // torque 0.4-0.8 N m lower on each set; x3 and x30 in the README). Why was not isolated: it
  // scales Q, and with it the action gradient the actor follows, against the actor's smoothness
  // and saturation terms (fixed weights), and the critic's TD errors against its gradient clip.
  // The HUALEX rewards are not small as the rig's were (default gains, pilot B: -0.45 per sample
  // at the hip, -1.2 at the knee, mostly the velocity error).
  c.reward_scale = 10.0;
  // Four transitions per RL step: decay the exploration over ~10 s of walking.
  c.exploration_decay_steps = 4000.0;
  // Why correlated noise and a smoothness term (measured with tune runs of table-c1's sequence,
  // 30 s per environment, pilots A/B/C, against the default fixed multi gains on the right hip and
  // knee nMSE of the last 10 s of each environment, 18 comparisons): a gain held for one 10 ms RL
  // step barely changes the tracking error, so white exploration gives the critic almost no
  // action signal and the policy random-walked (4-8 of 18 at least as good as the fixed gains,
  // alpha drifting to ~3 on stairs). Noise correlated over ~10 RL steps (c = 0.9: 100 ms, about
  // the horizon of discount 0.9) makes an explored gain last long enough to show in the error.
  // The policy also modulated the gains within the stride in ways that hurt (worse than fixed
  // gains equal to its mean); the temporal smoothness term keeps the gains steady across
  // consecutive states. With both and 2 updates per RL step: 13, 9 and 11 of 18 for learner
  // seeds 1-3 (table-c1's), 11 and 12 (white noise, 1 update: 8 and 0 of 18). Flat ground is
  // reliably better than the fixed gains; the slope's hip (best alpha ~4, flat's ~8) and the stairs
  // are not: the policy learned on flat carries over and re-adapts slowly.
  c.exploration_correlation = 0.9;
  c.action_smoothness_weight = 1.0;
  c.min_replay_size = 256;
  c.seed = seed;
  return c;
}

JointFeatures hualex_joint_features() {
  JointFeatures features{};
  for (int joint = 0; joint < joints::kHualexJointCount; ++joint) {
    features[static_cast<size_t>(joint)] =
        joints::hualex_joint_kind(joint) == joints::JointKind::kHip ? kHipFeature : kKneeFeature;
  }
  return features;
}

DdpgConfig ddpg_preset(const std::string& plant, std::uint64_t seed) {
  if (plant == "1dof") return one_dof_ddpg_config(seed);
  if (plant == "hualex") return hualex_ddpg_config(seed);
  throw std::invalid_argument("unknown plant '" + plant + "' (expected 1dof or hualex)");
}

JointFeatures joint_features(const std::string& plant) {
  if (plant == "1dof") return {};
  if (plant == "hualex") return hualex_joint_features();
  throw std::invalid_argument("unknown plant '" + plant + "' (expected 1dof or hualex)");
}

int updates_per_rl_step(const std::string& plant) {
  if (plant == "1dof") return kOneDofUpdatesPerRlStep;
  if (plant == "hualex") return kHualexUpdatesPerRlStep;
  throw std::invalid_argument("unknown plant '" + plant + "' (expected 1dof or hualex)");
}

double learner_updates_per_second(const std::string& plant) {
  constexpr double kRlStepsPerSecond = 100.0;  // the 10 ms RL step
  return updates_per_rl_step(plant) * kRlStepsPerSecond;
}

namespace {

// A setting: its name and where it goes (integer settings take a whole number).
struct DdpgSetting {
  const char* name;
  bool integer;
  std::function<void(DdpgConfig&, double)> set;
  std::function<double(const DdpgConfig&)> get;
};

const std::vector<DdpgSetting>& ddpg_settings() {
  // A setting that reads and writes the scalar `member` of the config.
#define EXO_DDPG_SETTING(name, integer, member)                           \
  DdpgSetting {                                                           \
    name, integer,                                                        \
        [](DdpgConfig& c, double v) {                                     \
          c.member = static_cast<std::decay_t<decltype(c.member)>>(v);    \
        },                                                                \
        [](const DdpgConfig& c) { return static_cast<double>(c.member); } \
  }
  static const std::vector<DdpgSetting> settings = {
      EXO_DDPG_SETTING("discount", false, discount),
      EXO_DDPG_SETTING("target_mix", false, target_mix),
      EXO_DDPG_SETTING("actor_learning_rate", false, actor_learning_rate),
      EXO_DDPG_SETTING("critic_learning_rate", false, critic_learning_rate),
      EXO_DDPG_SETTING("gradient_clip_norm", false, gradient_clip_norm),
      EXO_DDPG_SETTING("actor_saturation_penalty", false, actor_saturation_penalty),
      EXO_DDPG_SETTING("action_smoothness_weight", false, action_smoothness_weight),
      EXO_DDPG_SETTING("reward_scale", false, reward_scale),
      EXO_DDPG_SETTING("exploration_std_initial", false, exploration_std_initial),
      EXO_DDPG_SETTING("exploration_std_final", false, exploration_std_final),
      EXO_DDPG_SETTING("exploration_decay_steps", false, exploration_decay_steps),
      EXO_DDPG_SETTING("exploration_correlation", false, exploration_correlation),
      EXO_DDPG_SETTING("alpha_max", false, action_high[0]),
      EXO_DDPG_SETTING("p_max", false, action_high[1]),
      EXO_DDPG_SETTING("d_max", false, action_high[2]),
      EXO_DDPG_SETTING("state_scale_theta", false, state_scale[0]),
      EXO_DDPG_SETTING("state_scale_theta_dot", false, state_scale[1]),
      EXO_DDPG_SETTING("state_scale_theta_ddot", false, state_scale[2]),
      EXO_DDPG_SETTING("batch_size", true, batch_size),
      EXO_DDPG_SETTING("min_replay_size", true, min_replay_size),
      EXO_DDPG_SETTING("actor_update_interval", true, actor_update_interval),
      EXO_DDPG_SETTING("target_policy_noise", false, target_policy_noise),
      EXO_DDPG_SETTING("target_noise_clip", false, target_noise_clip),
      EXO_DDPG_SETTING("critic_huber_delta", false, critic_huber_delta),
      EXO_DDPG_SETTING("actor_learning_rate_decay_steps", false, actor_learning_rate_decay_steps),
      EXO_DDPG_SETTING("actor_learning_rate_final", false, actor_learning_rate_final),
  };
#undef EXO_DDPG_SETTING
  return settings;
}

}  // namespace

std::vector<std::string> ddpg_setting_names() {
  std::vector<std::string> names;
  for (const DdpgSetting& s : ddpg_settings()) names.emplace_back(s.name);
  return names;
}

std::string ddpg_setting_list() {
  std::string list;
  for (const std::string& n : ddpg_setting_names()) list += (list.empty() ? "" : ", ") + n;
  return list;
}

namespace {

std::invalid_argument bad_setting(const std::string& what, const std::string& why) {
  return std::invalid_argument("learner setting '" + what + "': " + why);
}

// The setting called `field`; throws for an unknown one, listing the known ones.
const DdpgSetting& find_setting(const std::string& field, const std::string& what) {
  for (const DdpgSetting& s : ddpg_settings()) {
    if (field == s.name) return s;
  }
  throw bad_setting(what, "unknown field '" + field + "' (known: " + ddpg_setting_list() + ")");
}

// Checks the value (`text` is how it was written), sets it on a copy, validates that and only
// then replaces config: a refused change changes nothing.
void set_validated(DdpgConfig& config, const DdpgSetting& setting, double value,
                   const std::string& text, const std::string& what) {
  if (!std::isfinite(value)) throw bad_setting(what, "'" + text + "' is not a finite number");
  if (setting.integer && (value != std::floor(value) || value < 0.0 || value > 1e9)) {
    throw bad_setting(what, "'" + text + "' is not a whole number");
  }
  DdpgConfig changed = config;
  setting.set(changed, value);
  try {
    changed.validate();
  } catch (const std::invalid_argument& e) {
    throw bad_setting(what, e.what());
  }
  config = std::move(changed);
}

}  // namespace

std::string apply_ddpg_setting(DdpgConfig& config, const std::string& assignment) {
  const std::size_t eq = assignment.find('=');
  if (eq == std::string::npos) throw bad_setting(assignment, "expected FIELD=VALUE");
  const std::string name = assignment.substr(0, eq), text = assignment.substr(eq + 1);
  const DdpgSetting& setting = find_setting(name, assignment);
  char* end = nullptr;
  double value = text.empty() ? NAN : std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size()) value = NAN;  // trailing characters
  set_validated(config, setting, value, text, assignment);
  return name;
}

std::string ddpg_setting_text(double value) {
  std::ostringstream text;
  text << value;
  return text.str();
}

std::vector<std::pair<std::string, double>> ddpg_setting_changes(const DdpgConfig& preset,
                                                                 const DdpgConfig& config) {
  std::vector<std::pair<std::string, double>> changes;
  for (const DdpgSetting& s : ddpg_settings()) {
    const double value = s.get(config);
    if (value != s.get(preset)) changes.emplace_back(s.name, value);
  }
  return changes;
}

std::string ddpg_setting_changes_text(const DdpgConfig& preset, const DdpgConfig& config) {
  std::string text;
  for (const auto& [name, value] : ddpg_setting_changes(preset, config)) {
    text += (text.empty() ? "" : " ") + name + "=" + ddpg_setting_text(value);
  }
  return text.empty() ? "none" : text;
}

void apply_ddpg_setting(DdpgConfig& config, const std::string& field, double value) {
  const std::string text = ddpg_setting_text(value);
  const std::string what = field + "=" + text;
  set_validated(config, find_setting(field, what), value, text, what);
}

}  // namespace exo::learning
