#include "adaptation_experiment.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <stdexcept>

#include "learner_options.hpp"
#include "metrics/tracking_metrics.hpp"
#include "parallel_jobs.hpp"
#include "plot/figure.hpp"

namespace exo::sim {
namespace {

struct MeanStd {
  double mean = NAN, std = NAN;
};

MeanStd mean_std(const std::vector<AdaptationScore>& scores, bool nmse) {
  MeanStd r;
  if (scores.empty()) return r;
  double sum = 0.0;
  for (const auto& s : scores) sum += nmse ? s.nmse : s.rms_interaction_nm;
  r.mean = sum / static_cast<double>(scores.size());
  if (scores.size() < 2) return r;
  double sq = 0.0;
  for (const auto& s : scores) {
    const double d = (nmse ? s.nmse : s.rms_interaction_nm) - r.mean;
    sq += d * d;
  }
  r.std = std::sqrt(sq / static_cast<double>(scores.size() - 1));
  return r;
}

// nMSE (mean over joints) per bin of a trace, times shifted by `offset_s`.
AdaptationCurve binned_nmse(const std::string& label, const std::vector<HualexTraceSample>& trace,
                            double bin_s, double offset_s) {
  AdaptationCurve curve;
  curve.label = label;
  std::array<metrics::TrackingMetrics, 4> bin{};
  double bin_start = trace.empty() ? 0.0 : trace.front().time_s;
  auto flush = [&](double end_s) {
    double sum = 0.0;
    for (auto& m : bin) {
      sum += m.summary().nmse;
      m.reset();
    }
    curve.time_s.push_back(0.5 * (bin_start + end_s) + offset_s);
    curve.nmse.push_back(sum / 4.0);
  };
  for (const auto& s : trace) {
    if (s.time_s >= bin_start + bin_s) {
      flush(bin_start + bin_s);
      bin_start += bin_s;
    }
    for (size_t j = 0; j < 4; ++j)
      bin[j].add(s.pilot_rad[j], s.exo_rad[j], s.interaction_nm[j], s.torque_nm[j]);
  }
  if (!trace.empty() && bin[0].summary().samples > 0) flush(trace.back().time_s);
  return curve;
}

AdaptationCurve concatenated(const std::string& label, const AdaptationCurve& before,
                             const AdaptationCurve& after) {
  AdaptationCurve c{label, before.time_s, before.nmse};
  c.time_s.insert(c.time_s.end(), after.time_s.begin(), after.time_s.end());
  c.nmse.insert(c.nmse.end(), after.nmse.begin(), after.nmse.end());
  return c;
}

nlohmann::json gains_json(const FixedGainSet& g) {
  const auto joints = g.joints();
  return {{"alpha", g.alpha},
          {"p_scale", g.p_scale},
          {"d_scale", g.d_scale},
          {"hip", {{"alpha", joints[0].alpha}, {"p", joints[0].p}, {"d", joints[0].d}}},
          {"knee", {{"alpha", joints[1].alpha}, {"p", joints[1].p}, {"d", joints[1].d}}}};
}

nlohmann::json per_seed_json(const std::vector<AdaptationScore>& scores) {
  nlohmann::json nmse = nlohmann::json::array(), rms = nlohmann::json::array(),
                 diverged = nlohmann::json::array();
  for (const auto& s : scores) {
    nmse.push_back(s.nmse);
    rms.push_back(s.rms_interaction_nm);
    diverged.push_back(s.diverged);
  }
  return {{"nmse", nmse}, {"rms_interaction_torque_nm", rms}, {"diverged", diverged}};
}

constexpr std::array<const char*, 4> kControllers{"fixed_tuned_before", "online",
                                                  "frozen_at_change", "fixed_tuned_after"};

const std::vector<AdaptationScore>& scores_of(const AdaptationChangeResult& c, size_t controller) {
  switch (controller) {
    case 0:
      return c.fixed_tuned_before;
    case 1:
      return c.online;
    case 2:
      return c.frozen_at_change;
    default:
      return c.fixed_tuned_after;
  }
}

// The goal: online beats fixed_tuned_before by >= 20 % nMSE and comes within 10 % of the
// oracle (mean over seeds).
constexpr double kGoalImprovement = 0.20;
constexpr double kGoalOracleGap = 0.10;

}  // namespace

AdaptationCondition adaptation_before_condition() {
  return {"before",
          "pilot B, flat ground, exact model, no payload, natural cadence",
          hualex::PilotId::kB,
          0.0,
          0.0,
          1.0};
}

std::vector<AdaptationCondition> adaptation_changes() {
  const AdaptationCondition b = adaptation_before_condition();
  std::vector<AdaptationCondition> changes(4, b);
  changes[0].name = "model_error";
  changes[0].description = "true link masses and inertias 20 % above the identified model";
  changes[0].model_error = 0.2;
  changes[1].name = "payload";
  changes[1].description = "a 10 kg payload in the backpack";
  changes[1].payload_kg = 10.0;
  changes[2].name = "cadence";
  changes[2].description = "stride frequency 30 % above the natural cadence";
  changes[2].cadence_factor = 1.3;
  changes[3].name = "pilot";
  changes[3].description = "pilot B swapped for pilot C";
  changes[3].pilot = hualex::PilotId::kC;
  return changes;
}

learning::DdpgConfig AdaptationOptions::learner_config(std::uint64_t seed) const {
  learning::DdpgConfig config = hualex_ddpg_config(seed);
  for (const std::string& assignment : learner_settings)
    learning::apply_ddpg_setting(config, assignment);
  return config;
}

void AdaptationOptions::validate() const {
  auto positive = [](double v) { return v > 0.0 && std::isfinite(v); };
  if (seeds < 1) throw std::invalid_argument("adaptation: seeds must be >= 1");
  if (first_seed < 1) throw std::invalid_argument("adaptation: the first seed must be >= 1");
  if (!positive(before_s) || !positive(after_s) || !positive(tuning_walk_s) || !positive(bin_s)) {
    throw std::invalid_argument("adaptation: walk durations and the bin must be > 0 s");
  }
  if (!positive(tuning_score_s) || tuning_score_s > tuning_walk_s) {
    throw std::invalid_argument(
        "adaptation: the tuning score window must be > 0 s and within the walk");
  }
  if (grid_alpha.empty() || grid_p_scale.empty() || grid_d_scale.empty()) {
    throw std::invalid_argument("adaptation: every tuning grid axis needs at least one value");
  }
  for (double a : grid_alpha) {
    if (!(a >= 1.0) || !std::isfinite(a))
      throw std::invalid_argument("adaptation: grid alpha must be >= 1");
  }
  for (const auto* axis : {&grid_p_scale, &grid_d_scale}) {
    for (double v : *axis) {
      if (!(v >= 0.0) || !std::isfinite(v))
        throw std::invalid_argument("adaptation: grid scales must be >= 0");
    }
  }
  if (updates_per_step < 0)
    throw std::invalid_argument("adaptation: updates per step must be >= 0");
  if (const std::string why = controller::reward_weights_error(reward_k1, reward_k2); !why.empty())
    throw std::invalid_argument("adaptation: " + why);
  // Every grid point's gains must be ones the learner could choose.
  const learning::DdpgConfig box = learner_config(first_seed);
  for (double a : grid_alpha) {
    for (double ps : grid_p_scale) {
      for (double ds : grid_d_scale) {
        const auto joints = FixedGainSet{a, ps, ds}.joints();
        for (std::size_t j = 0; j < joints.size(); ++j) {
          const control::MultiControllerGains& g = joints[j];
          const double v[3] = {g.alpha, g.p, g.d};
          for (int k = 0; k < 3; ++k) {
            if (v[k] < box.action_low(k) || v[k] > box.action_high(k)) {
              char text[240];
              std::snprintf(text, sizeof text,
                            "adaptation: the tuning grid point alpha %g, P x%g, D x%g gives joint %zu "
                            "%s %g, outside the learner's action box [%g, %g]",
                            a, ps, ds, j, k == 0 ? "alpha" : k == 1 ? "P" : "D", v[k],
                            box.action_low(k), box.action_high(k));
              throw std::invalid_argument(text);
            }
          }
        }
      }
    }
  }
}

std::array<control::MultiControllerGains, 4> FixedGainSet::joints() const {
  std::array<control::MultiControllerGains, 4> g{};
  for (int j = 0; j < 4; ++j) {
    const auto d = hualex_default_gains(control::ControllerMode::kMulti, j);
    g[static_cast<size_t>(j)] = {alpha, p_scale * d.p, d_scale * d.d};
  }
  return g;
}

HualexScenario adaptation_scenario(const AdaptationCondition& condition, std::uint64_t walk_seed,
                                   double duration_s, double score_s) {
  HualexScenario sc;
  sc.pilot = condition.pilot;
  sc.terrain = HualexTerrain::kFlat;
  sc.controller = control::ControllerMode::kMulti;
  sc.plant.model_error = condition.model_error;
  sc.plant.payload_kg = condition.payload_kg;
  sc.plant.pilot_motion.cadence_factor = condition.cadence_factor;
  sc.plant.pilot_motion.speed_change_factor = 1.0;  // the change under test is the only one
  sc.plant.pilot_motion.seed = walk_seed;
  sc.plant.sensor_seed = walk_seed;
  sc.duration_s = duration_s;
  sc.score_window_s = score_s;
  return sc;
}

AdaptationScore adaptation_score(const HualexRunResult& run) {
  AdaptationScore s;
  double nmse = 0.0;
  for (const auto& j : run.last_window) nmse += j.nmse;
  s.nmse = nmse / 4.0;
  s.rms_interaction_nm = metrics::rms_interaction_over_joints(run.last_window);
  s.diverged = run.diverged;
  return s;
}

AdaptationResult run_adaptation(const AdaptationOptions& o) {
  o.validate();
  const auto start = std::chrono::steady_clock::now();
  const HualexAssets assets =
      HualexAssets::load(o.deploy_dir.empty() ? find_deploy_dir() : o.deploy_dir);
  AdaptationResult result;
  result.options = o;
  result.options.on_runs_planned = nullptr;
  result.options.on_run_finished = nullptr;
  result.before = adaptation_before_condition();
  const auto changes = adaptation_changes();
  std::vector<AdaptationCondition> conditions{result.before};
  conditions.insert(conditions.end(), changes.begin(), changes.end());

  std::vector<FixedGainSet> grid;
  for (double a : o.grid_alpha) {
    for (double p : o.grid_p_scale) {
      for (double d : o.grid_d_scale) grid.push_back({a, p, d});
    }
  }
  const auto seeds = static_cast<size_t>(o.seeds);
  const size_t n_changes = changes.size();
  const size_t total_runs = conditions.size() * grid.size() + seeds * (2 + 4 * n_changes);
  if (o.on_runs_planned) o.on_runs_planned(total_runs);
  auto finished = [&o] {
    if (o.on_run_finished) o.on_run_finished();
  };

  // Stage 1: the tuning grid on each condition's tuning walk.
  std::vector<std::vector<double>> grid_nmse(conditions.size(), std::vector<double>(grid.size()));
  {
    std::vector<std::function<void()>> jobs;
    for (size_t c = 0; c < conditions.size(); ++c) {
      for (size_t g = 0; g < grid.size(); ++g) {
        jobs.push_back([&, c, g] {
          HualexScenario sc = adaptation_scenario(conditions[c], o.tuning_walk_seed,
                                                  o.tuning_walk_s, o.tuning_score_s);
          sc.gains = grid[g].joints();
          const auto run = run_hualex(assets, sc);
          // A diverged point is never chosen.
          grid_nmse[c][g] =
              run.diverged ? std::numeric_limits<double>::infinity() : adaptation_score(run).nmse;
          finished();
        });
      }
    }
    run_parallel(jobs, o.jobs);
  }
  std::vector<AdaptationTuning> tuned(conditions.size());
  std::vector<size_t> tuned_index(conditions.size());
  for (size_t c = 0; c < conditions.size(); ++c) {
    const auto best =
        std::min_element(grid_nmse[c].begin(), grid_nmse[c].end()) - grid_nmse[c].begin();
    tuned_index[c] = static_cast<size_t>(best);
    tuned[c] = {grid[static_cast<size_t>(best)], grid_nmse[c][static_cast<size_t>(best)],
                grid.size()};
  }
  result.tuned_before = tuned[0];

  result.learner_before_change.resize(seeds);
  result.fixed_before_change.resize(seeds);
  result.changes.resize(n_changes);
  for (size_t c = 0; c < n_changes; ++c) {
    auto& ch = result.changes[c];
    ch.condition = changes[c];
    ch.tuned_after = tuned[c + 1];
    ch.before_gains_on_tuning_walk_nmse = grid_nmse[c + 1][tuned_index[0]];
    ch.fixed_tuned_before.resize(seeds);
    ch.online.resize(seeds);
    ch.frozen_at_change.resize(seeds);
    ch.fixed_tuned_after.resize(seeds);
  }
  // Figures: the first seed's curves, [change][controller] after and [controller] before.
  std::vector<std::array<AdaptationCurve, 4>> after_curves(n_changes);
  AdaptationCurve learner_before_curve, fixed_before_curve;
  const auto walk_seed = [](std::uint64_t seed, size_t segment) { return 100 * seed + segment; };

  // Stage 2: the pre-change learning walks (longest first) and every fixed-gain walk.
  std::vector<std::unique_ptr<learning::DdpgAgent>> at_change(seeds);
  {
    std::vector<std::function<void()>> jobs;
    for (size_t s = 0; s < seeds; ++s) {
      jobs.push_back([&, s] {
        const std::uint64_t seed = o.first_seed + s;
        auto agent = std::make_unique<learning::DdpgAgent>(o.learner_config(seed));
        HualexScenario sc =
            adaptation_scenario(result.before, walk_seed(seed, 0), o.before_s, o.after_s);
        sc.updates_per_rl_step = o.updates_per_step;
        sc.reward_k1 = o.reward_k1;
        sc.reward_k2 = o.reward_k2;
        const bool record = o.record_first_seed && s == 0;
        const auto run = run_hualex(assets, sc, agent.get(), record);
        result.learner_before_change[s] = adaptation_score(run);
        if (record) learner_before_curve = binned_nmse("learner", run.trace, o.bin_s, -o.before_s);
        at_change[s] = std::move(agent);
        finished();
      });
    }
    for (size_t s = 0; s < seeds; ++s) {
      jobs.push_back([&, s] {
        const std::uint64_t seed = o.first_seed + s;
        HualexScenario sc =
            adaptation_scenario(result.before, walk_seed(seed, 0), o.before_s, o.after_s);
        sc.gains = tuned[0].gains.joints();
        const bool record = o.record_first_seed && s == 0;
        const auto run = run_hualex(assets, sc, nullptr, record);
        result.fixed_before_change[s] = adaptation_score(run);
        if (record) fixed_before_curve = binned_nmse("fixed", run.trace, o.bin_s, -o.before_s);
        finished();
      });
      for (size_t c = 0; c < n_changes; ++c) {
        for (size_t which : {size_t{0}, size_t{3}}) {
          jobs.push_back([&, s, c, which] {
            const std::uint64_t seed = o.first_seed + s;
            HualexScenario sc =
                adaptation_scenario(changes[c], walk_seed(seed, c + 1), o.after_s, o.after_s);
            sc.gains = (which == 0 ? tuned[0] : tuned[c + 1]).gains.joints();
            const bool record = o.record_first_seed && s == 0;
            const auto run = run_hualex(assets, sc, nullptr, record);
            auto& ch = result.changes[c];
            (which == 0 ? ch.fixed_tuned_before : ch.fixed_tuned_after)[s] = adaptation_score(run);
            if (record)
              after_curves[c][which] = binned_nmse(kControllers[which], run.trace, o.bin_s, 0.0);
            finished();
          });
        }
      }
    }
    run_parallel(jobs, o.jobs);
  }

  // Stage 3: from each seed's learner at the change, the online and the frozen branch (copies).
  {
    std::vector<std::function<void()>> jobs;
    for (size_t s = 0; s < seeds; ++s) {
      for (size_t c = 0; c < n_changes; ++c) {
        for (size_t which : {size_t{1}, size_t{2}}) {
          jobs.push_back([&, s, c, which] {
            const std::uint64_t seed = o.first_seed + s;
            learning::DdpgAgent agent = *at_change[s];
            HualexScenario sc =
                adaptation_scenario(changes[c], walk_seed(seed, c + 1), o.after_s, o.after_s);
            sc.updates_per_rl_step = which == 1 ? o.updates_per_step : 0;
            sc.reward_k1 = o.reward_k1;
            sc.reward_k2 = o.reward_k2;
            const bool record = o.record_first_seed && s == 0;
            const auto run = run_hualex(assets, sc, &agent, record);
            auto& ch = result.changes[c];
            (which == 1 ? ch.online : ch.frozen_at_change)[s] = adaptation_score(run);
            if (record)
              after_curves[c][which] = binned_nmse(kControllers[which], run.trace, o.bin_s, 0.0);
            finished();
          });
        }
      }
    }
    run_parallel(jobs, o.jobs);
  }
  if (o.record_first_seed) {
    for (size_t c = 0; c < n_changes; ++c) {
      auto& curves = result.changes[c].curves;
      curves.push_back(concatenated("fixed tuned before", fixed_before_curve, after_curves[c][0]));
      curves.push_back(concatenated("online", learner_before_curve, after_curves[c][1]));
      curves.push_back(after_curves[c][2]);
      curves.back().label = "frozen at change";
      curves.push_back(after_curves[c][3]);
      curves.back().label = "fixed tuned after (oracle)";
    }
  }
  result.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

nlohmann::json adaptation_json(const AdaptationResult& r) {
  const auto& o = r.options;
  nlohmann::json j;
  j["score"] =
      "nmse (mean over the four joints) and rms_interaction_torque_nm (RMS over the four "
      "joints) over the after_s seconds after the change; mean and sample std over the seeds";
  j["before"] = {{"condition", r.before.description},
                 {"tuned_gains", gains_json(r.tuned_before.gains)},
                 {"tuning_walk_nmse", r.tuned_before.nmse},
                 {"learner", per_seed_json(r.learner_before_change)},
                 {"fixed_tuned_before", per_seed_json(r.fixed_before_change)},
                 {"score", "the last after_s seconds of the pre-change walk"}};
  for (const auto& ch : r.changes) {
    nlohmann::json c;
    c["description"] = ch.condition.description;
    for (size_t k = 0; k < kControllers.size(); ++k) {
      const auto& scores = scores_of(ch, k);
      const MeanStd n = mean_std(scores, true), t = mean_std(scores, false);
      c[kControllers[k]] = n.mean;
      c["nmse_std"][kControllers[k]] = n.std;
      c["rms_interaction_torque_nm"][kControllers[k]] = t.mean;
      c["rms_interaction_torque_nm_std"][kControllers[k]] = t.std;
      c["per_seed"][kControllers[k]] = per_seed_json(scores);
    }
    const double a = mean_std(ch.fixed_tuned_before, true).mean;
    const double b = mean_std(ch.online, true).mean;
    const double d = mean_std(ch.fixed_tuned_after, true).mean;
    const double improvement = 1.0 - b / a, gap = b / d - 1.0;
    c["goal"] = {{"online_improvement_over_fixed_tuned_before", improvement},
                 {"online_excess_over_fixed_tuned_after", gap},
                 {"beats_fixed_tuned_before_by_20_percent", improvement >= kGoalImprovement},
                 {"within_10_percent_of_fixed_tuned_after", gap <= kGoalOracleGap}};
    c["tuned_gains_after"] = gains_json(ch.tuned_after.gains);
    c["tuning_walk_nmse"] = {{"fixed_tuned_after", ch.tuned_after.nmse},
                             {"fixed_tuned_before", ch.before_gains_on_tuning_walk_nmse}};
    j["changes"][ch.condition.name] = c;
  }
  j["seeds"] = o.seeds;
  j["first_seed"] = o.first_seed;
  j["before_s"] = o.before_s;
  j["after_s"] = o.after_s;
  j["updates_per_rl_step"] = o.updates_per_step;
  j["reward_weights"] = {{"k1", o.reward_k1}, {"k2", o.reward_k2}};
  // What the learners run differently from the preset, by field; {} for none.
  j["learner_settings"] =
      learner_settings_json(hualex_ddpg_config(o.first_seed), o.learner_config(o.first_seed));
  j["tuning"] = {{"search",
                  "exhaustive grid: alpha x P scale x D scale of the default multi gains "
                  "(hip P 60, D 2; knee P 20, D 0.8), one alpha for all joints; score: mean "
                  "nMSE of the four joints over the last tuning_score_s of one tuning walk "
                  "per condition, shared by all seeds"},
                 {"grid_alpha", o.grid_alpha},
                 {"grid_p_scale", o.grid_p_scale},
                 {"grid_d_scale", o.grid_d_scale},
                 {"walk_s", o.tuning_walk_s},
                 {"score_s", o.tuning_score_s},
                 {"walk_seed", o.tuning_walk_seed}};
  j["goal"] =
      "online beats fixed_tuned_before by >= 20 % nMSE and is within 10 % of fixed_tuned_after";
  j["wall_seconds"] = r.wall_seconds;
  return j;
}

void print_adaptation_markdown(const AdaptationResult& r, std::FILE* out) {
  const auto& o = r.options;
  std::fprintf(
      out,
      "HUALEX adaptation: %d seeds, learner %.0f s on the before condition (%s)%s, then %.0f s "
      "scored after the change; nMSE (mean of 4 joints), mean +- sd over seeds\n\n",
      o.seeds, o.before_s, r.before.description.c_str(),
      [&] {
        std::string changed;
        for (const std::string& a : o.learner_settings)
          changed += (changed.empty() ? " (learner preset changed: " : ", ") + a;
        if (!controller::are_paper_reward_weights(o.reward_k1, o.reward_k2))
          changed += (changed.empty() ? " (" : ", ") +
                     controller::reward_weights_text(o.reward_k1, o.reward_k2);
        return changed.empty() ? changed : changed + ")";
      }()
          .c_str(),
      o.after_s);
  std::fprintf(out,
               "| change | fixed tuned before (a) | online (b) | frozen at change (c) | fixed "
               "tuned after (d) "
               "| (b) vs (a) [goal >= 20 %%] | (b) vs (d) [goal <= +10 %%] "
               "|\n|---|---|---|---|---|---|---|\n");
  for (const auto& ch : r.changes) {
    std::fprintf(out, "| %s |", ch.condition.name.c_str());
    for (size_t k = 0; k < kControllers.size(); ++k) {
      const MeanStd n = mean_std(scores_of(ch, k), true);
      std::fprintf(out, " %.4f +- %.4f |", n.mean, n.std);
    }
    const double a = mean_std(ch.fixed_tuned_before, true).mean;
    const double b = mean_std(ch.online, true).mean;
    const double d = mean_std(ch.fixed_tuned_after, true).mean;
    std::fprintf(out, " %+.0f %% %s | %+.0f %% %s |\n", 100.0 * (1.0 - b / a),
                 1.0 - b / a >= kGoalImprovement ? "met" : "not met", 100.0 * (b / d - 1.0),
                 b / d - 1.0 <= kGoalOracleGap ? "met" : "not met");
  }
  std::fprintf(
      out,
      "\nRMS interaction torque over the same 30 s (N m)\n\n| change | (a) | (b) | (c) | (d) |\n"
      "|---|---|---|---|---|\n");
  for (const auto& ch : r.changes) {
    std::fprintf(out, "| %s |", ch.condition.name.c_str());
    for (size_t k = 0; k < kControllers.size(); ++k) {
      const MeanStd t = mean_std(scores_of(ch, k), false);
      std::fprintf(out, " %.1f +- %.1f |", t.mean, t.std);
    }
    std::fprintf(out, "\n");
  }
  const MeanStd lb = mean_std(r.learner_before_change, true),
                fb = mean_std(r.fixed_before_change, true);
  std::fprintf(
      out,
      "\nBefore the change (last %.0f s of the pre-change walk): learner nMSE %.4f +- %.4f, "
      "fixed tuned before %.4f +- %.4f\n",
      o.after_s, lb.mean, lb.std, fb.mean, fb.std);
  auto gains = [](const FixedGainSet& g) {
    char b[96];
    std::snprintf(b, sizeof b, "alpha %g, P x%g, D x%g", g.alpha, g.p_scale, g.d_scale);
    return std::string(b);
  };
  std::fprintf(out, "\nTuned gains (grid of %zu points, tuning-walk nMSE): before: %s (%.4f)",
               r.tuned_before.grid_points, gains(r.tuned_before.gains).c_str(),
               r.tuned_before.nmse);
  for (const auto& ch : r.changes) {
    std::fprintf(out, "; %s: %s (%.4f; before's gains %.4f)", ch.condition.name.c_str(),
                 gains(ch.tuned_after.gains).c_str(), ch.tuned_after.nmse,
                 ch.before_gains_on_tuning_walk_nmse);
  }
  std::fprintf(out, "\n\nwall time %.1f s\n", r.wall_seconds);
}

std::vector<std::string> write_adaptation_figures(const AdaptationResult& r,
                                                  const std::string& out_dir) {
  if (!r.options.record_first_seed) {
    throw std::invalid_argument(
        "adaptation figures: the run did not record the first seed's traces");
  }
  plot::Figure figure;
  char title[160];
  std::snprintf(title, sizeof title,
                "HUALEX adaptation, seed %llu: nMSE in %g s bins (change at t = 0)",
                static_cast<unsigned long long>(r.options.first_seed), r.options.bin_s);
  figure.title = title;
  figure.panel_height_px = 320;
  for (const auto& ch : r.changes) {
    plot::Panel panel;
    panel.title = ch.condition.name + ": " + ch.condition.description;
    panel.x_label = "time from the change (s)";
    panel.y_label = "nMSE";
    panel.log_y = true;
    for (const auto& c : ch.curves) panel.series.push_back({c.label, c.time_s, c.nmse});
    panel.vertical_markers.push_back({0.0, "change"});
    figure.panels.push_back(std::move(panel));
  }
  const std::string path = out_dir + "/adaptation_nmse.png";
  plot::write_png(figure, path);
  return {path};
}

}  // namespace exo::sim
