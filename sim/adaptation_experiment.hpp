#pragma once
// exo-sim experiment adaptation: does online learning of (alpha, P, D) earn its place against
// fixed gains when the walking conditions change?
//
// One "before" condition (HUALEX, pilot B, flat ground, exact model, no payload, natural cadence,
// no speed change) and four changes of it, one at a time: model error 0 -> 20 %, a 10 kg payload
// in the backpack, cadence up 30 %, pilot B swapped for pilot C. Per seed, the learner walks the
// before condition from fresh networks (the pre-change run); at the change its state (networks,
// optimisers, replay buffer, exploration noise process) is copied into two branches that walk the
// changed condition for after_s seconds:
//   online            the learner keeps updating;
//   frozen_at_change  no more updates, the same exploration noise draws (the noise has its own
//                     random engine, so it continues identically);
// and two fixed-gain controllers walk the same changed condition (same pilot and sensor seeds):
//   fixed_tuned_before  the gains that scored best on the before condition's tuning walk;
//   fixed_tuned_after   the gains that scored best on the changed condition's tuning walk (the
//                       oracle: it knows the change).
// The change happens at a segment boundary: the plant, the estimators and the gait classifier
// start afresh with the new condition (a pilot cannot be swapped mid-stride either); only the
// learner carries over.
//
// Tuning: an exhaustive grid over (alpha, P scale, D scale), the same alpha for all four joints
// and P, D as multiples of the default multi gains (hip P 60, D 2; knee P 20, D 0.8), each point
// scored by the mean nMSE of the four joints over the last tuning_score_s of one tuning walk per
// condition (its own pilot and sensor seeds, shared by all scoring seeds).
//
// Score: nMSE (mean over the four joints) and RMS interaction torque (over the four joints) over
// the after_s seconds after the change; means and sample standard deviations over the seeds.
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "controller/controller_core.hpp"
#include "hualex_simulation.hpp"

namespace exo::sim {

struct AdaptationCondition {
  std::string name;  // "before" or the change's key
  std::string description;
  hualex::PilotId pilot = hualex::PilotId::kB;
  double model_error = 0.0;
  double payload_kg = 0.0;
  double cadence_factor = 1.0;
};

// The before condition and the four changes (model_error, payload, cadence, pilot), in that order.
AdaptationCondition adaptation_before_condition();
std::vector<AdaptationCondition> adaptation_changes();

struct AdaptationOptions {
  int seeds = 5;
  std::uint64_t first_seed = 1;  // seeds first_seed .. first_seed + seeds - 1
  double before_s = 60.0;        // the learner's pre-change walk
  double after_s = 30.0;         // scored
  double tuning_walk_s = 12.0;
  double tuning_score_s = 10.0;  // the last part of the tuning walk
  std::uint64_t tuning_walk_seed = 9001;
  // The tuning grid, inside the HUALEX learner's action box (alpha 1..8, P 0..100, D 0..8:
  // learning::hualex_ddpg_config, with learner_settings), so the oracle has no gains the learner
  // could not choose; validate() rejects a grid that leaves it.
  std::vector<double> grid_alpha{2.0, 4.0, 6.0, 8.0};
  std::vector<double> grid_p_scale{0.5, 1.0, 1.5};       // hip P up to 90
  std::vector<double> grid_d_scale{1.0, 2.0, 3.0, 4.0};  // hip D up to 8
  int updates_per_step = kHualexUpdatesPerRlStep;  // pre-change and online (frozen: 0)
  // The learner's reward r = -(k1 e^2 + k2 e'^2) (DESIGN.md; the paper's weights 1 and 2). The
  // score is the position nMSE whatever the weights; the fixed gains do not use them.
  double reward_k1 = controller::kPaperRewardK1;
  double reward_k2 = controller::kPaperRewardK2;
  // FIELD=VALUE changes of the HUALEX learner preset (learning::apply_ddpg_setting), in order;
  // the action box they leave is the one the grid must stay inside.
  std::vector<std::string> learner_settings;
  int jobs = 0;                                    // 0: one per core
  std::string deploy_dir;                          // the assets; empty: hualex::find_deploy_dir()
  bool record_first_seed = false;                  // traces of the first seed (figures)
  double bin_s = 2.0;                              // the figures' nMSE bins
  // Progress: called once with the number of runs, then after each run (any thread).
  std::function<void(std::size_t)> on_runs_planned;
  std::function<void()> on_run_finished;

  // Throws std::invalid_argument naming the first bad field.
  void validate() const;
  // The learner preset for a seed with learner_settings applied (throws as apply_ddpg_setting).
  learning::DdpgConfig learner_config(std::uint64_t seed) const;
};

struct FixedGainSet {
  double alpha = 4.0, p_scale = 1.0, d_scale = 1.0;
  std::array<control::MultiControllerGains, 4> joints() const;  // scaled default multi gains
};

struct AdaptationTuning {
  FixedGainSet gains;
  double nmse = 0.0;  // of the chosen point on the condition's tuning walk
  std::size_t grid_points = 0;
};

struct AdaptationScore {
  double nmse = 0.0;  // mean over the four joints
  double rms_interaction_nm = 0.0;
  bool diverged = false;
};

// nMSE (mean over joints) per bin_s bin of the first seed's runs, time relative to the change.
struct AdaptationCurve {
  std::string label;
  std::vector<double> time_s, nmse;
};

struct AdaptationChangeResult {
  AdaptationCondition condition;
  AdaptationTuning tuned_after;
  double before_gains_on_tuning_walk_nmse = 0.0;  // fixed_tuned_before on this tuning walk
  // Per seed, in seed order.
  std::vector<AdaptationScore> fixed_tuned_before, online, frozen_at_change, fixed_tuned_after;
  std::vector<AdaptationCurve> curves;  // with record_first_seed: the pre-change and after runs
};

struct AdaptationResult {
  AdaptationOptions options;
  AdaptationCondition before;
  AdaptationTuning tuned_before;
  // The last after_s of the pre-change walk, per seed: the learner and the before-tuned gains.
  std::vector<AdaptationScore> learner_before_change, fixed_before_change;
  std::vector<AdaptationChangeResult> changes;
  double wall_seconds = 0.0;
};

// The scenario of one walk in `condition` (seeded by walk_seed), duration_s long, scored over
// its last score_s.
HualexScenario adaptation_scenario(const AdaptationCondition& condition, std::uint64_t walk_seed,
                                   double duration_s, double score_s);
// nMSE (mean over joints) and RMS interaction torque of a run's last window.
AdaptationScore adaptation_score(const HualexRunResult& run);

AdaptationResult run_adaptation(const AdaptationOptions& options);

// The JSON of `exo-sim experiment adaptation --json` (README: its fields).
nlohmann::json adaptation_json(const AdaptationResult& result);
void print_adaptation_markdown(const AdaptationResult& result, std::FILE* out);
// Figures (PNG) into out_dir; needs record_first_seed. Returns the paths written.
std::vector<std::string> write_adaptation_figures(const AdaptationResult& result,
                                                  const std::string& out_dir);

}  // namespace exo::sim
