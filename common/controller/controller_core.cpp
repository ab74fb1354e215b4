#include "controller/controller_core.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace exo::controller {

namespace {

// The supervisor's rate limit steps once per control sample: the core's period.
SafetySupervisorConfig with_sample_period(SafetySupervisorConfig safety, double sample_period_s) {
  safety.sample_period_s = sample_period_s;
  return safety;
}

// The action that, unlimited, gives the applied torque (TransitionAction::kApplied).
std::array<double, 3> applied_action(const std::array<double, 3>& chosen, double applied_dot_demanded,
                                     double demanded_squared) {
  if (!(demanded_squared > 0.0) || !(applied_dot_demanded < demanded_squared)) return chosen;
  const double s = std::max(0.0, applied_dot_demanded / demanded_squared);
  const double amplification = s * (1.0 - 1.0 / chosen[0]);  // 1 - 1/alpha'
  return {1.0 / (1.0 - amplification), s * chosen[1], s * chosen[2]};
}

}  // namespace

std::string reward_weight_text(double k) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", k);
  return text;
}

std::string reward_weights_error(double k1, double k2) {
  if (!std::isfinite(k1) || !std::isfinite(k2) || !(k1 >= 0.0) || !(k2 >= 0.0))
    return "the reward weights must be finite and >= 0 (k1 " + reward_weight_text(k1) + ", k2 " +
           reward_weight_text(k2) + ")";
  if (k1 + k2 <= 0.0) return "the reward weights are both 0: no reward";
  return {};
}

std::string reward_weights_text(double k1, double k2) {
  return "reward -(" + reward_weight_text(k1) + " e^2 + " + reward_weight_text(k2) + " e'^2)";
}

ControllerCore::ControllerCore(const ControllerCoreConfig& config,
                               std::unique_ptr<JointSpaceController> law, RlAgent* agent)
    : config_(config),
      law_(std::move(law)),
      agent_(agent),
      supervisor_(with_sample_period(config.safety, config.sample_period_s),
                  law_ ? law_->joint_count() : 1) {
  if (!law_) throw std::invalid_argument("controller: no control law");
  if (config_.rl_period_samples < 1)
    throw std::invalid_argument("controller: RL period must be >= 1 sample");
  if (!(config_.sample_period_s > 0.0))
    throw std::invalid_argument("controller: sample period must be > 0 s");
  if (const std::string why = reward_weights_error(config_.reward_k1, config_.reward_k2);
      !why.empty())
    throw std::invalid_argument("controller: " + why);
  for (const auto& g : config_.default_gains) {
    if (!control::gains_are_valid(g)) {
      throw std::invalid_argument("controller: default gains must have alpha >= 1, P >= 0, D >= 0");
    }
  }
  gains_ = config_.default_gains;
  last_output_.gains = gains_;
  default_margin_ = std::numeric_limits<double>::infinity();
  for (int j = 0; j < law_->joint_count(); ++j) {
    const auto jj = static_cast<size_t>(j);
    default_margin_ =
        std::min(default_margin_, small_gain_margin(config_.stability_models[jj], gains_[jj]));
  }
  stability_margin_ = default_margin_;
}

const ControllerStepOutput& ControllerCore::on_state_timeout() {
  supervisor_.on_state_timeout();
  step_unsafe_ = true;
  last_output_.torques.torque.fill(0.0);
  last_output_.torques.sac.fill(0.0);
  last_output_.torques.pd.fill(0.0);
  last_output_.rl_step = false;
  last_output_.mode = supervisor_.mode();
  last_output_.reason = supervisor_.reason();
  last_output_.enable = false;
  return last_output_;
}

void ControllerCore::accumulate_reward(const JointStateInput& state, const TruthInput& truth) {
  if (!truth.valid && config_.reward_without_truth == RewardWithoutTruth::kSkip) {
    ++counters_.skipped_rewards;
    return;
  }
  const int n = law_->joint_count();
  for (int j = 0; j < n; ++j) {
    const auto jj = static_cast<size_t>(j);
    double e, e_rate;
    if (truth.valid) {
      e = truth.pilot_position[jj] - truth.exo_position[jj];
      e_rate = truth.pilot_velocity[jj] - truth.exo_velocity[jj];
    } else {
      e = last_output_.torques.desired[jj].position - state.joints[jj].position;
      e_rate = last_output_.torques.desired[jj].velocity - state.joints[jj].velocity;
    }
    const double r = -(config_.reward_k1 * e * e + config_.reward_k2 * e_rate * e_rate);
    reward_sum_[jj] += r;
    counters_.reward_total += r;
  }
  counters_.reward_terms += static_cast<uint64_t>(n);
  ++reward_count_;
  ++(truth.valid ? counters_.truth_rewards : counters_.fallback_rewards);
}

void ControllerCore::end_rl_step(const JointStateInput& state, double now_s) {
  const int n = law_->joint_count();
  bool finite = true;
  for (int j = 0; j < n; ++j) {
    const auto& s = state.joints[static_cast<size_t>(j)];
    finite = finite && std::isfinite(s.position) && std::isfinite(s.velocity) &&
             std::isfinite(s.acceleration);
  }
  ++counters_.rl_steps;
  if (!finite) {
    // Do not learn across a corrupt state; the gains in force stay (the law zeroes the torque).
    ++counters_.unlearnable_rl_steps;
    have_previous_ = false;
    return;
  }
  if (step_unsafe_ && have_previous_) ++counters_.unsafe_rl_steps;
  if (agent_ != nullptr && have_previous_ && reward_count_ == 0 && !step_unsafe_)
    ++counters_.rewardless_rl_steps;
  if (agent_ != nullptr && have_previous_ && reward_count_ > 0 && !step_unsafe_) {
    for (int j = 0; j < n; ++j) {
      const auto jj = static_cast<size_t>(j);
      const auto& s = state.joints[jj];
      TransitionRecord t;
      t.joint = static_cast<uint32_t>(j);
      t.state = previous_state_[jj];
      t.action = previous_action_[jj];
      if (config_.transition_action == TransitionAction::kApplied) {
        t.action = applied_action(previous_action_[jj], applied_dot_demanded_[jj], demanded_squared_[jj]);
        if (t.action != previous_action_[jj]) ++counters_.limited_transitions;
      }
      t.reward = reward_sum_[jj] / reward_count_;
      t.next_state = {s.position, s.velocity, s.acceleration};
      ++(agent_->observe(t) ? counters_.transitions_queued : counters_.transitions_dropped);
    }
    agent_->end_of_transitions();
  }
  bool learned = true;
  double margin = std::numeric_limits<double>::infinity();
  bool projection_failed = false;  // kProject: a joint whose defaults fail the check too
  int joint_violations = 0;
  uint64_t joints_projected = 0;
  for (int j = 0; j < n; ++j) {
    const auto jj = static_cast<size_t>(j);
    const auto& s = state.joints[jj];
    const auto& defaults = config_.default_gains[jj];
    control::MultiControllerGains g = defaults;
    if (agent_ == nullptr || !agent_->act(j, s, defaults, now_s, g)) {
      g = defaults;
      learned = false;
      ++counters_.default_gain_actions;
    }
    double joint_margin = small_gain_margin(config_.stability_models[jj], g);
    // NaN (cannot happen for valid gains) counts as violated.
    if (!(joint_margin >= config_.stability_margin_min)) {
      ++joint_violations;
      if (config_.stability_check == StabilityCheck::kProject) {
        if (const auto projected = project_onto_stability_margin(
                config_.stability_models[jj], defaults, g, config_.stability_margin_min)) {
          g = projected->gains;
          joint_margin = projected->margin;
          ++joints_projected;
        } else {
          projection_failed = true;
        }
      }
    }
    gains_[jj] = g;
    margin = std::min(margin, joint_margin);
    previous_state_[jj] = {s.position, s.velocity, s.acceleration};
    previous_action_[jj] = {g.alpha, g.p, g.d};
    reward_sum_[jj] = 0.0;
    applied_dot_demanded_[jj] = 0.0;
    demanded_squared_[jj] = 0.0;
  }
  reward_count_ = 0;
  have_previous_ = true;
  step_unsafe_ = !supervisor_.enabled();  // this sample belongs to the step that starts here
  // A violation is an RL step whose chosen gains fail for some joint; kProject then runs the
  // projected gains (which pass) unless some joint could not be projected.
  if (joint_violations > 0) ++counters_.stability_violations;
  if (!projection_failed)
    counters_.stability_projections += joints_projected;  // else: the defaults run
  const bool stable = joint_violations == 0 ||
                      (config_.stability_check == StabilityCheck::kProject && !projection_failed);
  supervisor_.on_gains(learned, stable || config_.stability_check == StabilityCheck::kReport);
  stability_margin_ = margin;
  if (supervisor_.use_default_gains()) {
    // Degraded: the defaults are in force for this RL step (the transition records them: the
    // learner learns from what was applied).
    for (int j = 0; j < n; ++j) {
      const auto jj = static_cast<size_t>(j);
      gains_[jj] = config_.default_gains[jj];
      previous_action_[jj] = {gains_[jj].alpha, gains_[jj].p, gains_[jj].d};
    }
    stability_margin_ = default_margin_;
  }
}

std::optional<StabilityCheck> stability_check_from_name(std::string_view name) {
  if (name == "enforce") return StabilityCheck::kEnforce;
  if (name == "project") return StabilityCheck::kProject;
  if (name == "report") return StabilityCheck::kReport;
  return std::nullopt;
}

learning::ActionProjector stability_projector(const StabilityJointModel& model,
                                              const control::MultiControllerGains& defaults,
                                              double margin_min) {
  if (!(small_gain_margin(model, defaults) >= margin_min)) {
    throw std::invalid_argument(
        "stability projector: the default gains fail the small-gain check themselves");
  }
  return [model, defaults, margin_min](Eigen::Ref<Eigen::VectorXd> action) {
    if (action.size() != 3) return;  // (alpha, P, D) only
    const control::MultiControllerGains chosen{action(0), action(1), action(2)};
    if (const auto projected = project_onto_stability_margin(model, defaults, chosen, margin_min)) {
      action << projected->gains.alpha, projected->gains.p, projected->gains.d;
    }
  };
}

std::optional<StabilityProjection> project_onto_stability_margin(
    const StabilityJointModel& model, const control::MultiControllerGains& defaults,
    const control::MultiControllerGains& chosen, double margin_min) {
  const auto passes = [&](const StabilityProjection& p) {
    return p.margin >= margin_min;  // false for NaN
  };
  const auto with_margin = [&](const control::MultiControllerGains& g) {
    return StabilityProjection{g, small_gain_margin(model, g)};
  };
  if (const auto as_chosen = with_margin(chosen); passes(as_chosen)) return as_chosen;
  const StabilityProjection at_defaults = with_margin(defaults);
  if (!passes(at_defaults)) return std::nullopt;
  const double a_default = 1.0 - 1.0 / defaults.alpha;
  const double a_chosen = 1.0 - 1.0 / chosen.alpha;
  const auto at = [&](double l) {
    const double a = a_default + l * (a_chosen - a_default);  // in [0, 1): alpha >= 1 at both ends
    return control::MultiControllerGains{1.0 / (1.0 - a), defaults.p + l * (chosen.p - defaults.p),
                                         defaults.d + l * (chosen.d - defaults.d)};
  };
  StabilityProjection best = at_defaults;  // the passing point at lo
  double lo = 0.0;                         // passes
  double hi = 1.0;                         // fails
  for (int i = 0; i < 24; ++i) {
    const double mid = 0.5 * (lo + hi);
    const StabilityProjection candidate = with_margin(at(mid));
    if (passes(candidate)) {
      lo = mid;
      best = candidate;
    } else {
      hi = mid;
    }
  }
  return best;
}

ControllerStepOutput ControllerCore::step(const JointStateInput& state, const GaitInput& gait,
                                          const TruthInput& truth, double now_s,
                                          double gait_age_s) {
  ++counters_.steps;
  const bool new_sample = !started_ || state.sample_index != last_sample_;
  if (!new_sample) {
    // The same sample again (a lock-step re-send, a duplicate): the same answer, and the law's
    // state (phase blend, which needs increasing time) does not advance.
    ++counters_.repeated_samples;
    ControllerStepOutput again = last_output_;
    again.rl_step = false;
    return again;
  }
  ControllerStepOutput out;
  if (started_ && state.sample_index > last_sample_ + 1) {
    counters_.skipped_samples += state.sample_index - last_sample_ - 1;
  }

  supervisor_.on_state(state, gait_age_s);
  if (!supervisor_.enabled()) step_unsafe_ = true;

  // The reward of the RL step in progress accumulates once per new sample.
  if (have_previous_) accumulate_reward(state, truth);

  const bool rl_boundary =
      !started_ || state.sample_index % static_cast<uint64_t>(config_.rl_period_samples) == 0;
  if (rl_boundary) {
    end_rl_step(state, now_s);
    out.rl_step = true;
  }

  law_->compute(state, gait, static_cast<double>(state.sample_index) * config_.sample_period_s,
                gains_, out.torques);
  if (out.torques.state_invalid) ++counters_.invalid_states;
  supervisor_.limit(state, out.torques);
  for (int j = 0; j < law_->joint_count(); ++j) {
    const auto jj = static_cast<size_t>(j);
    const double demanded = out.torques.sac[jj] + out.torques.pd[jj];
    applied_dot_demanded_[jj] += out.torques.torque[jj] * demanded;
    demanded_squared_[jj] += demanded * demanded;
  }
  out.mode = supervisor_.mode();
  out.reason = supervisor_.reason();
  out.enable = supervisor_.enabled() && !out.torques.state_invalid;
  out.stability_margin = stability_margin_;
  out.gains = gains_;
  last_output_ = out;
  started_ = true;
  last_sample_ = state.sample_index;
  return out;
}

}  // namespace exo::controller
