#include "table_c1_command.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli_error.hpp"
#include "hualex_plots.hpp"
#include "hualex_simulation.hpp"
#include "learner_options.hpp"
#include "learning/presets.hpp"
#include "metrics/tracking_metrics.hpp"
#include "parallel_jobs.hpp"
#include "progress_reporter.hpp"

namespace exo::sim {
namespace {

constexpr std::array<HualexTerrain, 3> kSeedOrder{HualexTerrain::kFlat, HualexTerrain::kSlope,
                                                  HualexTerrain::kStairs};
constexpr std::array<hualex::PilotId, 3> kPilots{hualex::PilotId::kA, hualex::PilotId::kB,
                                                 hualex::PilotId::kC};

struct PaperRow {
  double actor_s, critic_s;
};
constexpr std::array<PaperRow, 3> kPaper{{{23.0, 4.0}, {24.0, 3.5}, {32.0, 3.0}}};

// Convergence time (seed Fig. C3 shows the learning curves of one pilot's run; Table C1 gives one
// actor and one critic time per pilot). The three environments follow each other with one agent,
// and each new terrain perturbs the losses again, so a criterion over the whole run mostly
// measures whether the last environment settled. We therefore measure it where the seed's
// numbers can be compared: on the first environment (flat ground), from fresh networks, with
// common/learning's convergence_time_s (the 2 s moving average of the loss stays within 5 % of
// its value at the end of the flat segment, held for at least 2 s). The whole-run times are
// reported as well (usually not converged), and the settling times: the same with the band 5 %
// of the moving average's largest distance from that final value (ConvergenceBand::kExcursion),
// which does not depend on the loss's offset (the actor's loss is -Q, of either sign).
constexpr const char* kConvergenceDefinition =
    "per pilot, on the first environment (flat ground, from freshly initialised networks): the "
    "earliest time after which the 2 s trailing moving average of the loss stays within 5 % of its "
    "value at the end of the flat segment (held >= 2 s; null if it never settled); time from the "
    "start of the flat walk, one RL step = 10 ms with four transitions. *_whole_run_s: the same "
    "criterion over flat + slope + stairs back to back. *_settling_s: as *_s with the band 5 % of "
    "the largest distance of the moving average from its final value (a settling time: offset- and "
    "scale-free)";

// --seeds K runs the table for the learner seeds seed, seed + 10, ..., seed + 10 (K - 1): a seed
// serves three pilots (seed, seed + 1, seed + 2), so a stride of 10 keeps the seeds' runs apart.
constexpr uint64_t kSeedStride = 10;

std::vector<learning::LossSample> until(const std::vector<learning::LossSample>& series, double end_s) {
  std::vector<learning::LossSample> out;
  for (const auto& sample : series) {
    if (sample.time_s <= end_s) out.push_back(sample);
  }
  return out;
}

struct PilotOutcome {
  std::array<HualexRunResult, 3> runs;   // per environment, in the seed's order
  std::array<HualexRunResult, 3> fixed;  // the same walks with the default fixed multi gains
  // The control run: the same walks with the same learner (seed, config: the same initial actor
  // and exploration-noise draws) making no updates, the frozen initial actor.
  std::array<HualexRunResult, 3> frozen;
  std::vector<learning::LossSample> actor_loss, critic_loss;
  std::optional<double> actor_s, critic_s;                       // flat segment
  std::optional<double> actor_whole_run_s, critic_whole_run_s;   // all three environments
  std::optional<double> actor_settling_s, critic_settling_s;     // flat segment, excursion band
  std::vector<double> environment_starts_s;
};

// Score of a joint: the last score window of each environment, averaged over the environments.
double mean_over_environments(const std::array<HualexRunResult, 3>& runs, int joint, bool nmse) {
  double sum = 0.0;
  for (const auto& run : runs) {
    const auto& s = run.last_window[static_cast<size_t>(joint)];
    sum += nmse ? s.nmse : s.rms_interaction_torque_nm * s.rms_interaction_torque_nm;
  }
  return nmse ? sum / 3.0 : std::sqrt(sum / 3.0);
}

double rms_interaction(const HualexRunResult& run) {
  return metrics::rms_interaction_over_joints(run.last_window);
}

double mean_rms_interaction(const std::array<HualexRunResult, 3>& runs) {
  double sum_sq = 0.0;
  for (const auto& run : runs) sum_sq += rms_interaction(run) * rms_interaction(run);
  return std::sqrt(sum_sq / 3.0);
}

nlohmann::json mean_nmse_json(const std::array<HualexRunResult, 3>& runs) {
  return {{"right_hip", mean_over_environments(runs, control::kRightHip, true)},
          {"right_knee", mean_over_environments(runs, control::kRightKnee, true)},
          {"left_hip", mean_over_environments(runs, control::kLeftHip, true)},
          {"left_knee", mean_over_environments(runs, control::kLeftKnee, true)}};
}

nlohmann::json optional_json(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json();
}

nlohmann::json nmse_json(const std::array<metrics::TrackingSummary, 4>& s) {
  return {{"right_hip", s[control::kRightHip].nmse},
          {"right_knee", s[control::kRightKnee].nmse},
          {"left_hip", s[control::kLeftHip].nmse},
          {"left_knee", s[control::kLeftKnee].nmse}};
}

struct MeanSd {
  double mean = 0.0, sd = 0.0;  // sd: the sample standard deviation, 0 for one value
};

MeanSd mean_sd(const std::vector<double>& v) {
  MeanSd r;
  for (const double x : v) r.mean += x;
  r.mean /= static_cast<double>(v.size());
  if (v.size() > 1) {
    double sq = 0.0;
    for (const double x : v) sq += (x - r.mean) * (x - r.mean);
    r.sd = std::sqrt(sq / static_cast<double>(v.size() - 1));
  }
  return r;
}

// One pilot's outcomes over the seeds (one per seed, in --seeds order).
using PilotSeeds = std::vector<const PilotOutcome*>;

MeanSd over_seeds(const PilotSeeds& seeds,
                  const std::function<double(const PilotOutcome&)>& value) {
  std::vector<double> v;
  for (const PilotOutcome* o : seeds) v.push_back(value(*o));
  return mean_sd(v);
}

// A convergence time over the seeds: how many settled, and the mean of those that did.
struct Detected {
  int count = 0;
  std::optional<double> mean_s;
};

Detected detected(const PilotSeeds& seeds, std::optional<double> PilotOutcome::*time) {
  Detected d;
  double sum = 0.0;
  for (const PilotOutcome* o : seeds) {
    if (const auto& t = o->*time) {
      ++d.count;
      sum += *t;
    }
  }
  if (d.count > 0) d.mean_s = sum / d.count;
  return d;
}

constexpr std::array<std::pair<const char*, std::optional<double> PilotOutcome::*>, 6>
    kConvergenceFields{{
        {"actor_s", &PilotOutcome::actor_s},
        {"critic_s", &PilotOutcome::critic_s},
        {"actor_whole_run_s", &PilotOutcome::actor_whole_run_s},
        {"critic_whole_run_s", &PilotOutcome::critic_whole_run_s},
        {"actor_settling_s", &PilotOutcome::actor_settling_s},
        {"critic_settling_s", &PilotOutcome::critic_settling_s},
    }};

constexpr std::array<std::pair<const char*, int>, 4> kJoints{{{"right_hip", control::kRightHip},
                                                              {"right_knee", control::kRightKnee},
                                                              {"left_hip", control::kLeftHip},
                                                              {"left_knee", control::kLeftKnee}}};

// The runs the learner is compared with, by their JSON key.
constexpr std::array<std::pair<const char*, std::array<HualexRunResult, 3> PilotOutcome::*>, 2>
    kReferences{{{"fixed_gains", &PilotOutcome::fixed}, {"frozen_actor", &PilotOutcome::frozen}}};

// One seed's row of the JSON (the whole row when --seeds is 1).
nlohmann::json seed_row(const PilotOutcome& o) {
  nlohmann::json row;
  for (const auto& [name, field] : kConvergenceFields) row[name] = optional_json(o.*field);
  row["nmse"] = mean_nmse_json(o.runs);
  row["rms_interaction_torque_nm"] = mean_rms_interaction(o.runs);
  for (const auto& [name, runs] : kReferences) {
    row[name] = {{"nmse", mean_nmse_json(o.*runs)},
                 {"rms_interaction_torque_nm", mean_rms_interaction(o.*runs)}};
  }
  for (size_t e = 0; e < kSeedOrder.size(); ++e) {
    const auto& run = o.runs[e];
    nlohmann::json env = {
        {"nmse", nmse_json(run.last_window)},
        {"rms_interaction_torque_nm", rms_interaction(run)},
        {"phase_agreement", {{"left", run.phase_agreement[0]}, {"right", run.phase_agreement[1]}}},
        {"diverged", run.diverged},
        {"saturated_steps", run.controller.saturations}};
    for (const auto& [name, runs] : kReferences) {
      const HualexRunResult& reference = (o.*runs)[e];
      env[name] = {{"nmse", nmse_json(reference.last_window)},
                   {"rms_interaction_torque_nm", rms_interaction(reference)},
                   {"diverged", reference.diverged}};
    }
    row["environments"][to_string(kSeedOrder[e])] = env;
  }
  return row;
}

// The row of the means over the seeds: a seed's row's keys but the environments'
// phase_agreement (numbers are means), each nMSE with its _std beside it; convergence times are
// the mean over the seeds where the loss settled, and <name>_converged counts those seeds; an
// environment diverged if any seed's did.
nlohmann::json mean_row(const PilotSeeds& seeds) {
  nlohmann::json row;
  for (const auto& [name, field] : kConvergenceFields) {
    const Detected d = detected(seeds, field);
    row[name] = optional_json(d.mean_s);
    row[std::string(name) + "_converged"] = d.count;
  }
  const auto joint_stats = [&](const std::function<double(const PilotOutcome&, int)>& value,
                               nlohmann::json& mean, nlohmann::json& sd) {
    for (const auto& [name, joint] : kJoints) {
      const MeanSd m =
          over_seeds(seeds, [&, joint = joint](const PilotOutcome& o) { return value(o, joint); });
      mean[name] = m.mean;
      sd[name] = m.sd;
    }
  };
  joint_stats([](const PilotOutcome& o, int j) { return mean_over_environments(o.runs, j, true); },
              row["nmse"], row["nmse_std"]);
  row["rms_interaction_torque_nm"] =
      over_seeds(seeds, [](const PilotOutcome& o) { return mean_rms_interaction(o.runs); }).mean;
  for (const auto& [name, runs] : kReferences) {
    joint_stats([runs = runs](const PilotOutcome& o,
                              int j) { return mean_over_environments(o.*runs, j, true); },
                row[name]["nmse"], row[name]["nmse_std"]);
    row[name]["rms_interaction_torque_nm"] =
        over_seeds(seeds, [runs = runs](const PilotOutcome& o) {
          return mean_rms_interaction(o.*runs);
        }).mean;
  }
  for (size_t e = 0; e < kSeedOrder.size(); ++e) {
    nlohmann::json env;
    joint_stats([e](const PilotOutcome& o,
                    int j) { return o.runs[e].last_window[static_cast<size_t>(j)].nmse; },
                env["nmse"], env["nmse_std"]);
    env["rms_interaction_torque_nm"] =
        over_seeds(seeds, [e](const PilotOutcome& o) { return rms_interaction(o.runs[e]); }).mean;
    bool diverged = false;
    double saturated = 0.0;
    for (const PilotOutcome* o : seeds) {
      diverged = diverged || o->runs[e].diverged;
      saturated += static_cast<double>(o->runs[e].controller.saturations);
    }
    env["diverged"] = diverged;
    env["saturated_steps"] = saturated / static_cast<double>(seeds.size());
    for (const auto& [name, runs] : kReferences) {
      joint_stats(
          [e, runs = runs](const PilotOutcome& o, int j) {
            return (o.*runs)[e].last_window[static_cast<size_t>(j)].nmse;
          },
          env[name]["nmse"], env[name]["nmse_std"]);
      env[name]["rms_interaction_torque_nm"] =
          over_seeds(seeds, [e, runs = runs](const PilotOutcome& o) {
            return rms_interaction((o.*runs)[e]);
          }).mean;
      bool reference_diverged = false;
      for (const PilotOutcome* o : seeds)
        reference_diverged = reference_diverged || (o->*runs)[e].diverged;
      env[name]["diverged"] = reference_diverged;
    }
    row["environments"][to_string(kSeedOrder[e])] = env;
  }
  return row;
}

// Table C1's goal: learned below the default fixed gains in every right hip / right knee x pilot x
// environment cell, nMSE averaged over the seeds (18 cells).
struct Cell {
  std::string pilot, environment, joint;
  MeanSd learned, fixed, frozen;
  bool better() const { return learned.mean < fixed.mean; }
  bool better_than_frozen() const { return learned.mean < frozen.mean; }
};

// In pilot, environment (the seed's order), joint (right hip, right knee) order: the markdown
// table indexes them so.
std::vector<Cell> goal_cells(const std::array<PilotSeeds, 3>& by_pilot) {
  std::vector<Cell> cells;
  for (size_t p = 0; p < kPilots.size(); ++p) {
    for (size_t e = 0; e < kSeedOrder.size(); ++e) {
      for (const int joint : {control::kRightHip, control::kRightKnee}) {
        const auto j = static_cast<size_t>(joint);
        const auto nmse_of = [&](std::array<HualexRunResult, 3> PilotOutcome::*runs) {
          return over_seeds(
              by_pilot[p], [&](const PilotOutcome& o) { return (o.*runs)[e].last_window[j].nmse; });
        };
        cells.push_back({hualex::pilot_label(kPilots[p]), to_string(kSeedOrder[e]),
                         control::hualex_joint_name(joint), nmse_of(&PilotOutcome::runs),
                         nmse_of(&PilotOutcome::fixed), nmse_of(&PilotOutcome::frozen)});
      }
    }
  }
  return cells;
}

// One pilot's learners: one actor-critic for every joint, or per kind (the knees' from its own
// seed, so its initial weights and noise differ from the hips', 1'000'003 away from every
// pilot's).
struct PilotLearners {
  PilotLearners(const std::function<learning::DdpgConfig(uint64_t)>& config, uint64_t seed,
                bool per_kind)
      : hip(config(seed)) {
    if (per_kind) knee.emplace(config(seed + 1'000'003));
  }
  HualexLearners view() { return {&hip, knee ? &*knee : &hip}; }
  learning::DdpgAgent hip;
  std::optional<learning::DdpgAgent> knee;
};

}  // namespace

int table_c1_command(int argc, char** argv) {
  CLI::App app{"The seed's Table C1 on HUALEX: per pilot, one fresh actor-critic agent walks flat "
               "ground, a slope and stairs, learning online.",
               "exo-sim experiment table-c1"};
  bool json = false;
  std::string out_dir;
  double duration_s = 30.0;
  int jobs = 0;
  int updates_per_step = kHualexUpdatesPerRlStep;
  double model_error = 0.1;
  uint64_t seed_base = 1;
  int seed_count = 1;
  std::string learners = "joint-identity";
  std::vector<std::string> learner_sets;
  double reward_k1 = controller::kPaperRewardK1, reward_k2 = controller::kPaperRewardK2;
  app.add_flag("--json", json, "print one JSON object instead of the markdown table");
  app.add_option("--out", out_dir, "write the figures (PNG) into this directory");
  app.add_option("--duration", duration_s, "seconds of walking per environment")
      ->check(CLI::Range(11.0, 600.0))
      ->default_str("30");
  app.add_option("--jobs", jobs, "parallel pilots (0: one per core)")->check(CLI::Range(0, 64))->default_str("0");
  app.add_option("--updates-per-step", updates_per_step, "actor-critic updates per 10 ms RL step")
      ->check(CLI::Range(0, 100))
      ->default_str(std::to_string(kHualexUpdatesPerRlStep));
  app.add_option("--model-error", model_error, "true link masses/inertias are (1 + E) x identified")
      ->check(CLI::Range(0.0, 1.0))
      ->default_str("0.1");
  app.add_option("--seed", seed_base,
                 "seed of pilot A's learner and walks (B: seed + 1, C: seed + 2); results depend on it")
      ->check(CLI::Range(uint64_t{1}, uint64_t{1000000}))
      ->default_str("1");
  app.add_option(
         "--seeds", seed_count,
         "run the table for K learner seeds (seed, seed + 10, ...) and report the means over "
         "them, each seed's values in the JSON's per_seed")
      ->check(CLI::Range(1, 100))
      ->default_str("1");
  app.add_option("--learners", learners,
                 "joint-identity (the default, as exo-learner): one actor-critic for the four "
                 "joints on (theta, theta', theta'') and the joint's kind as a 4th state (-1 hip, "
                 "+1 knee); shared: the same without the joint's kind; "
                 "per-kind: one actor-critic for the hips and one for the knees (the curves and "
                 "convergence times are the hips' learner's)")
      ->check(CLI::IsMember({"shared", "joint-identity", "per-kind"}))
      ->default_str("joint-identity");
  add_learner_options(app, reward_k1, reward_k2, learner_sets,
                      "the table's nMSE is the position's whatever the weights; the fixed gains "
                      "use no reward",
                      "e.g. p_max=200 or reward_scale=1");
  if (!parse_command_line(app, argc, argv)) return 0;
  if (const std::string why = controller::reward_weights_error(reward_k1, reward_k2); !why.empty())
    throw UsageError("--reward-k1 / --reward-k2: " + why);
  if (!out_dir.empty()) create_output_directory(out_dir);
  const bool per_kind = learners == "per-kind";
  // joint-identity is the HUALEX preset's default (what exo-learner and exo-sim run --learn use);
  // per-kind's learners each serve one kind of joint and see the state alone, as measured.
  // --learner-set's changes go to every learner.
  const HualexLearnerState learner_state = learners == "joint-identity"
                                                ? HualexLearnerState::kJointIdentity
                                                : HualexLearnerState::kShared;
  const auto learner_config = [&](uint64_t seed) {
    learning::DdpgConfig config = hualex_ddpg_config(seed, learner_state);
    for (const std::string& assignment : learner_sets)
      learning::apply_ddpg_setting(config, assignment);
    return config;
  };
  // A bad setting is a usage error before anything runs (the jobs' learner_config calls cannot
  // throw after this one); the JSON's learner_settings holds the changes, by field.
  try {
    (void)learner_config(seed_base);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--learner-set: ") + e.what());
  }
  // What the learners run differently from the preset, by field (a field set to the preset's
  // own value is no change), as exo-sim run's and exo-learner's.
  const nlohmann::json learner_settings =
      learner_settings_json(hualex_ddpg_config(seed_base, learner_state), learner_config(seed_base));

  const auto start = std::chrono::steady_clock::now();
  const HualexAssets assets = HualexAssets::load(find_deploy_dir());
  std::vector<uint64_t> seeds;
  for (int k = 0; k < seed_count; ++k)
    seeds.push_back(seed_base + kSeedStride * static_cast<uint64_t>(k));
  std::vector<std::array<PilotOutcome, 3>> by_seed(seeds.size());
  // Progress on stderr only (stdout is the table or the JSON): per seed, pilot and environment,
  // the learning run, its fixed-gain reference and its frozen-actor control.
  ProgressReporter progress("table-c1", seeds.size() * kPilots.size() * kSeedOrder.size() * 3);
  std::vector<std::function<void()>> pilot_jobs;
  for (size_t job = 0; job < seeds.size() * kPilots.size(); ++job) {
    pilot_jobs.push_back([&, k = job / kPilots.size(), p = job % kPilots.size()] {
      const uint64_t seed = seeds[k] + p;
      PilotLearners learning_set(learner_config, seed, per_kind);
      const HualexLearners learners_of_run = learning_set.view();
      const learning::DdpgAgent& agent = learning_set.hip;  // the curves' learner
      // The frozen control: the same learners again (the same initial actors and noise draws),
      // walking the same three environments one after the other without updates.
      PilotLearners frozen_set(learner_config, seed, per_kind);
      const HualexLearners frozen_learners = frozen_set.view();
      const int joints_served = per_kind ? 2 : 4;
      PilotOutcome& out = by_seed[k][p];
      for (size_t e = 0; e < kSeedOrder.size(); ++e) {
        HualexScenario sc;
        sc.pilot = kPilots[p];
        sc.terrain = kSeedOrder[e];
        sc.controller = control::ControllerMode::kMulti;
        sc.plant.model_error = model_error;
        sc.plant.pilot_motion.seed = 100 * seed + e;
        sc.plant.pilot_motion.speed_change_time_s = 0.5 * duration_s;
        sc.plant.sensor_seed = 100 * seed + e;
        sc.duration_s = duration_s;
        sc.updates_per_rl_step = updates_per_step;
        sc.reward_k1 = reward_k1;
        sc.reward_k2 = reward_k2;
        out.environment_starts_s.push_back(static_cast<double>(e) * duration_s);
        const bool record =
            k == 0 && kPilots[p] == hualex::PilotId::kB && sc.terrain == HualexTerrain::kFlat;
        out.runs[e] = run_hualex(assets, sc, learners_of_run, record);
        progress.advance();
        HualexScenario frozen_sc = sc;
        frozen_sc.updates_per_rl_step = 0;
        out.frozen[e] = run_hualex(assets, frozen_sc, frozen_learners);
        progress.advance();
        // The reference: the same pilot, seeds and terrain with the default fixed gains.
        for (int j = 0; j < 4; ++j) {
          sc.gains[static_cast<size_t>(j)] = hualex_default_gains(control::ControllerMode::kMulti, j);
        }
        out.fixed[e] = run_hualex(assets, sc);
        progress.advance();
      }
      out.actor_loss = hualex_actor_loss(agent, 0.01, joints_served);
      out.critic_loss = hualex_critic_loss(agent, 0.01, joints_served);
      out.actor_s = learning::convergence_time_s(until(out.actor_loss, duration_s));
      out.critic_s = learning::convergence_time_s(until(out.critic_loss, duration_s));
      out.actor_whole_run_s = learning::convergence_time_s(out.actor_loss);
      out.critic_whole_run_s = learning::convergence_time_s(out.critic_loss);
      learning::ConvergenceCriterion settling;
      settling.band = learning::ConvergenceBand::kExcursion;
      out.actor_settling_s =
          learning::convergence_time_s(until(out.actor_loss, duration_s), settling);
      out.critic_settling_s =
          learning::convergence_time_s(until(out.critic_loss, duration_s), settling);
    });
  }
  run_parallel(pilot_jobs, jobs);
  const std::array<PilotOutcome, 3>& outcomes = by_seed.front();  // the figures: the first seed
  std::array<PilotSeeds, 3> by_pilot;
  for (const auto& seed_outcomes : by_seed) {
    for (size_t p = 0; p < kPilots.size(); ++p) by_pilot[p].push_back(&seed_outcomes[p]);
  }
  const std::vector<Cell> cells = goal_cells(by_pilot);
  // The cells where the learner is not better than a reference; the goals count the others.
  const auto worse_than = [&](bool (Cell::*is_better)() const) {
    std::vector<const Cell*> worse;
    for (const Cell& c : cells) {
      if (!(c.*is_better)()) worse.push_back(&c);
    }
    return worse;
  };
  const std::vector<const Cell*> worse_than_fixed = worse_than(&Cell::better);
  const std::vector<const Cell*> worse_than_frozen = worse_than(&Cell::better_than_frozen);
  const int cells_better = static_cast<int>(cells.size() - worse_than_fixed.size());
  const int cells_better_than_frozen = static_cast<int>(cells.size() - worse_than_frozen.size());
  progress.finish();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  if (!out_dir.empty()) {
    std::vector<HualexLearningCurve> curves;
    for (size_t p = 0; p < kPilots.size(); ++p) {
      curves.push_back({std::string("pilot ") + hualex::pilot_label(kPilots[p]), outcomes[p].actor_loss,
                        outcomes[p].critic_loss, outcomes[p].environment_starts_s});
    }
    const std::string curves_path = out_dir + "/table_c1_learning_curves.png";
    write_hualex_learning_plot(curves, "HUALEX learning curves (flat, slope, stairs; seed Fig. C3)",
                               curves_path);
    std::fprintf(stderr, "wrote %s\n", curves_path.c_str());
    const auto& flat_b = outcomes[1].runs[0];
    const std::string tracking_path = out_dir + "/table_c1_pilot_b_tracking.png";
    write_hualex_tracking_plot(flat_b, "Pilot B, flat ground, right leg: last 10 s (seed Fig. C4)",
                               std::max(0.0, flat_b.sim_seconds - 10.0), flat_b.sim_seconds,
                               tracking_path);
    std::fprintf(stderr, "wrote %s\n", tracking_path.c_str());
  }

  if (json) {
    nlohmann::json j;
    for (size_t p = 0; p < kPilots.size(); ++p) {
      nlohmann::json row =
          seeds.size() == 1 ? seed_row(*by_pilot[p].front()) : mean_row(by_pilot[p]);
      for (size_t k = 0; k < seeds.size(); ++k) {
        nlohmann::json one = seed_row(*by_pilot[p][k]);
        one["seed"] = seeds[k] + p;
        row["per_seed"].push_back(one);
      }
      j["pilots"][hualex::pilot_label(kPilots[p])] = row;
      j["paper"][hualex::pilot_label(kPilots[p])] = {{"actor_s", kPaper[p].actor_s},
                                                      {"critic_s", kPaper[p].critic_s}};
    }
    j["score"] = "nmse and rms_interaction_torque_nm over the last 10 s of each environment, "
                 "averaged over flat, slope and stairs (environments: each one)";
    j["definition"] = kConvergenceDefinition;
    j["seeds"] = seeds;
    j["goal"] = {
        {"cells_better", cells_better},
        {"cells", static_cast<int>(cells.size())},
        {"definition",
         "right hip and right knee nMSE per pilot and environment, the mean over the seeds, "
         "below the default fixed gains' on the same walks"}};
    // The worse cells with the reference's mean by `key`.
    const auto worse_json = [](const std::vector<const Cell*>& worse, const char* key,
                               MeanSd Cell::*reference) {
      nlohmann::json out = nlohmann::json::array();
      for (const Cell* c : worse) {
        out.push_back({{"pilot", c->pilot},
                       {"environment", c->environment},
                       {"joint", c->joint},
                       {"learned", c->learned.mean},
                       {key, (c->*reference).mean}});
      }
      return out;
    };
    j["goal"]["worse"] = worse_json(worse_than_fixed, "fixed", &Cell::fixed);
    // The control: does learning, not the untrained actor's gains, make the difference?
    j["goal"]["frozen_actor"] = {
        {"cells_better", cells_better_than_frozen},
        {"cells", static_cast<int>(cells.size())},
        {"definition",
         "the same cells against the frozen initial actor (the same learner seed and config, the "
         "same exploration-noise draws and walks, no updates)"},
        {"worse", worse_json(worse_than_frozen, "frozen", &Cell::frozen)}};
    j["fixed_gains"] = "reference: the same walks (pilot, seeds, terrain) with the default fixed multi "
                       "gains (hip alpha 4, P 60, D 2; knee alpha 4, P 20, D 0.8), no learning";
    j["frozen_actor"] =
        "control: the same walks with each pilot's learner as it was initialised (the "
        "same seed and config), exploring with the same noise draws, making no "
        "updates";
    j["updates_per_rl_step"] = updates_per_step;
    j["seconds_per_environment"] = duration_s;
    j["model_error"] = model_error;
    j["learners"] = learners;
    j["learner_settings"] = learner_settings;
    j["reward_weights"] = {{"k1", reward_k1}, {"k2", reward_k2}};
    j["wall_seconds"] = wall;
    std::cout << j.dump() << std::endl;
  } else {
    const bool several = seeds.size() > 1;
    // One seed: the time or n/c; several: how many seeds settled, and the mean of their times.
    auto fmt = [&](size_t p, std::optional<double> PilotOutcome::*field) {
      char b[48];
      const Detected d = detected(by_pilot[p], field);
      if (!several) {
        if (d.mean_s)
          std::snprintf(b, sizeof b, "%.1f", *d.mean_s);
        else
          std::snprintf(b, sizeof b, "n/c");
      } else if (d.mean_s) {
        std::snprintf(b, sizeof b, "%d/%zu, %.1f", d.count, seeds.size(), *d.mean_s);
      } else {
        std::snprintf(b, sizeof b, "0/%zu", seeds.size());
      }
      return std::string(b);
    };
    auto nmse = [&](const MeanSd& m) {
      char b[48];
      if (several)
        std::snprintf(b, sizeof b, "%.4f +- %.4f", m.mean, m.sd);
      else
        std::snprintf(b, sizeof b, "%.4f", m.mean);
      return std::string(b);
    };
    std::string seed_list;
    for (const uint64_t sd : seeds)
      seed_list += (seed_list.empty() ? "" : ", ") + std::to_string(sd);
    std::printf(
        "HUALEX, %.0f s per environment (flat, slope, stairs), model error %.0f %%, learners "
        "%s%s, learner seed%s %s; nMSE and RMS tau_h over the last 10 s of each environment, "
        "averaged%s\n\n",
        duration_s, 100 * model_error, learners.c_str(),
        [&] {
          std::string changed;
          for (const std::string& a : learner_sets)
            changed += (changed.empty() ? " (preset changed: " : ", ") + a;
          if (!controller::are_paper_reward_weights(reward_k1, reward_k2))
            changed += (changed.empty() ? " (" : ", ") +
                       controller::reward_weights_text(reward_k1, reward_k2);
          return changed.empty() ? changed : changed + ")";
        }()
            .c_str(),
        several ? "s" : "", seed_list.c_str(),
        several ? ", then the mean (+- sd) over the seeds" : "");
    std::printf(
        "| pilot | actor (s) [paper] | critic (s) [paper] | actor settling (s) | critic settling "
        "(s) | "
        "nMSE right hip | right knee | left hip | left knee | RMS tau_h (N m) |\n"
        "|---|---|---|---|---|---|---|---|---|---|\n");
    for (size_t p = 0; p < kPilots.size(); ++p) {
      const PilotSeeds& o = by_pilot[p];
      const auto joint = [&](int j) {
        return nmse(over_seeds(
            o, [j](const PilotOutcome& x) { return mean_over_environments(x.runs, j, true); }));
      };
      std::printf(
          "| %s | %s [%.0f] | %s [%.1f] | %s | %s | %s | %s | %s | %s | %.1f |\n",
          hualex::pilot_label(kPilots[p]), fmt(p, &PilotOutcome::actor_s).c_str(),
          kPaper[p].actor_s, fmt(p, &PilotOutcome::critic_s).c_str(), kPaper[p].critic_s,
          fmt(p, &PilotOutcome::actor_settling_s).c_str(),
          fmt(p, &PilotOutcome::critic_settling_s).c_str(), joint(control::kRightHip).c_str(),
          joint(control::kRightKnee).c_str(), joint(control::kLeftHip).c_str(),
          joint(control::kLeftKnee).c_str(),
          over_seeds(o, [](const PilotOutcome& x) { return mean_rms_interaction(x.runs); }).mean);
    }
    std::printf("\nConvergence: %s.\n(n/c: not settled%s)\n\n", kConvergenceDefinition,
                several ? "; k/K, t: k of the K seeds settled, at t s on average" : "");
    std::printf(
        "Per environment, right hip / right knee nMSE, learned vs the default fixed gains and vs "
        "the frozen initial actor (same walks, same noise, no updates%s):\n\n"
        "| pilot | flat | slope | stairs |\n|---|---|---|---|\n",
        several ? "; means over the seeds" : "");
    for (size_t p = 0; p < kPilots.size(); ++p) {
      std::printf("| %s |", hualex::pilot_label(kPilots[p]));
      for (size_t e = 0; e < kSeedOrder.size(); ++e) {
        const Cell& hip = cells[(p * kSeedOrder.size() + e) * 2];
        const Cell& knee = cells[(p * kSeedOrder.size() + e) * 2 + 1];
        std::printf(" %.4f / %.4f (fixed %.4f / %.4f, frozen %.4f / %.4f) |", hip.learned.mean,
                    knee.learned.mean, hip.fixed.mean, knee.fixed.mean, hip.frozen.mean,
                    knee.frozen.mean);
      }
      std::printf("\n");
    }
    const auto print_goal = [&](int better, const char* against,
                                const std::vector<const Cell*>& worse_cells) {
      std::printf("\n%d of %zu cells better than %s", better, cells.size(), against);
      std::string worse;
      for (const Cell* c : worse_cells) {
        worse += (worse.empty() ? "" : ", ") + c->pilot + " " + c->environment + " " + c->joint;
      }
      std::printf("%s%s%s\n", worse.empty() ? "" : " (worse: ", worse.c_str(),
                  worse.empty() ? "" : ")");
    };
    print_goal(cells_better, "the fixed gains", worse_than_fixed);
    print_goal(cells_better_than_frozen, "the frozen initial actor", worse_than_frozen);
    std::printf("\nRMS tau_h (N m) learned / frozen initial actor / fixed gains%s:",
                several ? ", means over the seeds" : "");
    for (size_t p = 0; p < kPilots.size(); ++p) {
      const auto torque = [&](std::array<HualexRunResult, 3> PilotOutcome::*runs) {
        return over_seeds(by_pilot[p],
                          [runs](const PilotOutcome& x) { return mean_rms_interaction(x.*runs); })
            .mean;
      };
      std::printf("%s %s %.1f / %.1f / %.1f", p == 0 ? "" : ";", hualex::pilot_label(kPilots[p]),
                  torque(&PilotOutcome::runs), torque(&PilotOutcome::frozen),
                  torque(&PilotOutcome::fixed));
    }
    std::printf("\n");
    std::printf("\nwall time %.1f s\n", wall);
  }
  return 0;
}

}  // namespace exo::sim
