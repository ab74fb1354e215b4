#include "table_b1.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>

#include "controller/embedded_agents.hpp"
#include "parallel_jobs.hpp"
#include "plot/figure.hpp"

namespace exo::sim {
namespace {

constexpr double kRlPeriodS = 0.01;

Stat stat_of(const std::vector<double>& v) {
  Stat s;
  if (v.empty()) return {NAN, NAN};
  for (double x : v) s.mean += x;
  s.mean /= static_cast<double>(v.size());
  for (double x : v) s.std += (x - s.mean) * (x - s.mean);
  s.std = v.size() > 1 ? std::sqrt(s.std / static_cast<double>(v.size() - 1)) : 0.0;
  return s;
}

}  // namespace

learning::DiscreteQConfig table_b1_discrete_config() {
  learning::DiscreteQConfig c;
  // The state box covers what the rig visits and no more, so the 100 x 100 bins are spent on it:
  // the pilot swings +-0.5 rad with up to ~7 % amplitude variability (+-0.54 rad), and the fast
  // segment of the variable pattern peaks at 0.5 x 2 pi x 1.25 Hz x 1.07 ~ 4.2 rad/s.
  c.theta_min_rad = -0.6;
  c.theta_max_rad = 0.6;
  c.theta_dot_min_rad_per_s = -4.5;
  c.theta_dot_max_rad_per_s = 4.5;
  c.state_bins_per_axis = 100;
  c.alpha_min = 1.0;
  c.alpha_max = 10.0;
  c.alpha_levels = 100;
  // The comparator learns only alpha; its PD is a light fixed one (4 % of the cuff stiffness,
  // 1/6 of its damping), inside the continuous learner's box: it helps a little under model
  // error and costs little without.
  c.fixed_p = 5.0;
  c.fixed_d = 0.5;
  c.learning_rate = 0.1;
  c.discount = 0.9;
  // Epsilon-greedy on the same schedule as the continuous learner's noise (15 s decay).
  c.epsilon_initial = 0.3;
  c.epsilon_final = 0.02;
  c.epsilon_decay_steps = 1500.0;
  // Unvisited levels are unknown rather than optimistic zeros, and the greedy start is the same
  // mid-range alpha as the continuous learner's (see DiscreteQConfig).
  c.unvisited_levels_unknown = true;
  c.default_alpha = 5.5;
  return c;
}

learning::ConvergenceCriterion table_b1_convergence_criterion() {
  learning::ConvergenceCriterion c;
  c.window_s = 5.0;
  c.tolerance_fraction = 0.05;
  c.min_hold_s = 5.0;
  return c;
}

namespace {

OneDofScenario scenario_for(const TableB1Column& c, const TableB1Options& o, uint64_t seed) {
  OneDofScenario sc;
  sc.controller = control::ControllerMode::kMulti;
  sc.model_error = c.model_error;
  sc.pilot.pattern = c.pilot;
  sc.pilot.seed = seed;
  sc.duration_s = o.duration_s;
  sc.score_window_s = o.score_window_s;
  return sc;
}

struct RunOutcome {
  OneDofRunResult run;
  std::optional<double> actor_s, critic_s;
  std::vector<learning::LossSample> actor_loss, critic_loss;
};

// `updates` 0: the frozen-actor control -- the same initial actor, the same exploration noise
// (its own random stream, learning/ddpg_agent.hpp), no training.
RunOutcome run_continuous(const OneDofScenario& sc, const TableB1Options& o, uint64_t seed,
                          int updates, bool record) {
  auto config = o.actor_critic;
  config.seed = seed;
  learning::DdpgAgent agent(config);
  controller::DdpgRlAgent scheduler(agent, updates);
  RunOutcome out;
  out.run = run_one_dof(sc, &scheduler, record);
  out.actor_loss.reserve(agent.loss_history().size());
  out.critic_loss.reserve(agent.loss_history().size());
  for (const auto& r : agent.loss_history()) {
    const double t = static_cast<double>(r.transitions_observed) * kRlPeriodS;
    out.actor_loss.push_back({t, r.actor_loss});
    out.critic_loss.push_back({t, r.critic_loss});
  }
  out.actor_s = learning::convergence_time_s(out.actor_loss, o.convergence);
  out.critic_s = learning::convergence_time_s(out.critic_loss, o.convergence);
  return out;
}

RunOutcome run_discrete(const OneDofScenario& sc, const TableB1Options& o, uint64_t seed,
                        bool record) {
  auto config = o.discrete;
  config.seed = seed;
  learning::DiscreteQLearner learner(config);
  learner.reserve_history(static_cast<size_t>(sc.duration_s / kRlPeriodS) + 8);
  controller::DiscreteQRlAgent scheduler(learner);
  RunOutcome out;
  out.run = run_one_dof(sc, &scheduler, record);
  for (const auto& r : learner.td_loss_history()) {
    out.actor_loss.push_back({static_cast<double>(r.step) * kRlPeriodS, r.td_loss});
  }
  out.actor_s = learning::convergence_time_s(out.actor_loss, o.convergence);
  return out;
}

// Best fixed gains by nMSE over the last window of one run on the tuning seed.
control::MultiControllerGains tune(const TableB1Column& c, const TableB1Options& o,
                                   const std::vector<control::MultiControllerGains>& grid,
                                   std::vector<double>& scores) {
  scores.assign(grid.size(), INFINITY);
  for (size_t i = 0; i < grid.size(); ++i) {
    auto sc = scenario_for(c, o, o.tuning_seed);
    sc.gains = grid[i];
    const auto r = run_one_dof(sc);
    scores[i] = r.diverged ? INFINITY : r.last_window.nmse;
    if (o.on_run_finished) o.on_run_finished();
  }
  size_t best = 0;
  for (size_t i = 1; i < grid.size(); ++i) {
    if (scores[i] < scores[best]) best = i;
  }
  return grid[best];
}

}  // namespace

const std::vector<TableB1Column>& table_b1_columns() {
  static const std::vector<TableB1Column> columns{
      {"model_error_10", PilotPattern::kSine, 0.1},
      {"model_error_20", PilotPattern::kSine, 0.2},
      {"fixed_frequency", PilotPattern::kSine, 0.0},
      {"variable_frequency", PilotPattern::kVariable, 0.0},
  };
  return columns;
}

const std::map<std::string, std::map<std::string, double>>& table_b1_paper() {
  static const std::map<std::string, std::map<std::string, double>> paper{
      {"continuous",
       {{"model_error_10", 0.003}, {"model_error_20", 0.004}, {"fixed_frequency", 0.002},
        {"variable_frequency", 0.003}}},
      {"discrete",
       {{"model_error_10", 0.009}, {"model_error_20", 0.010}, {"fixed_frequency", 0.003},
        {"variable_frequency", 0.004}}},
  };
  return paper;
}

TableB1Result run_table_b1(const TableB1Options& o) {
  if (o.seeds < 1 || !(o.duration_s > o.score_window_s) || o.updates_per_step < 0) {
    throw std::invalid_argument("table-b1: need seeds >= 1, duration > score window, updates >= 0");
  }
  o.actor_critic.validate();
  o.discrete.validate();
  const auto start = std::chrono::steady_clock::now();
  std::vector<TableB1Column> columns;
  for (const auto& c : table_b1_columns()) {
    if (o.only_columns.empty() ||
        std::find(o.only_columns.begin(), o.only_columns.end(), c.name) != o.only_columns.end()) {
      columns.push_back(c);
    }
  }
  if (columns.empty()) {
    throw std::invalid_argument("table-b1: none of the requested columns exists (model_error_10, model_error_20, "
                                "fixed_frequency, variable_frequency)");
  }
  TableB1Result result;
  result.convergence = o.convergence;
  result.rows = {"continuous", "discrete", "sac", "multi", "frozen_actor"};
  for (const auto& c : columns) result.columns.push_back(c.name);

  // The grids span the learner's action bounds.
  const auto& low = o.actor_critic.action_low;
  const auto& high = o.actor_critic.action_high;
  std::vector<control::MultiControllerGains> sac_grid, multi_grid;
  for (int i = 0; i <= 12; ++i) sac_grid.push_back({low(0) + (high(0) - low(0)) * i / 12.0, 0, 0});
  for (int i = 0; i <= 4; ++i) {
    for (int j = 0; j <= 4; ++j) {
      for (int k = 0; k <= 3; ++k) {
        multi_grid.push_back({low(0) + (high(0) - low(0)) * i / 4.0,
                              low(1) + (high(1) - low(1)) * j * j / 16.0,
                              low(2) + (high(2) - low(2)) * k * k / 9.0});
      }
    }
  }

  const size_t n_cols = columns.size(), n_seeds = static_cast<size_t>(o.seeds);
  std::vector<control::MultiControllerGains> tuned_sac(n_cols), tuned_multi(n_cols);
  std::vector<std::function<void()>> tuning_jobs;
  for (size_t c = 0; c < n_cols; ++c) {
    tuning_jobs.push_back([&, c] {
      std::vector<double> scores;
      tuned_sac[c] = tune(columns[c], o, sac_grid, scores);
    });
    tuning_jobs.push_back([&, c] {
      std::vector<double> scores;
      tuned_multi[c] = tune(columns[c], o, multi_grid, scores);
    });
  }

  // rows x columns x seeds outcomes.
  const size_t n_rows = result.rows.size();
  std::vector<RunOutcome> outcomes(n_rows * n_cols * n_seeds);
  auto slot = [&](size_t row, size_t c, size_t s) -> RunOutcome& {
    return outcomes[(row * n_cols + c) * n_seeds + s];
  };
  auto run_finished = [&o] {
    if (o.on_run_finished) o.on_run_finished();
  };
  std::vector<std::function<void()>> learner_jobs, fixed_jobs;
  for (size_t c = 0; c < n_cols; ++c) {
    for (size_t s = 0; s < n_seeds; ++s) {
      const uint64_t seed = s + 1;
      learner_jobs.push_back([&, c, s, seed] {
        slot(0, c, s) =
            run_continuous(scenario_for(columns[c], o, seed), o, seed, o.updates_per_step, s == 0);
        run_finished();
      });
      learner_jobs.push_back([&, c, s, seed] {
        slot(4, c, s) = run_continuous(scenario_for(columns[c], o, seed), o, seed, 0, false);
        run_finished();
      });
      learner_jobs.push_back([&, c, s, seed] {
        slot(1, c, s) = run_discrete(scenario_for(columns[c], o, seed), o, seed, s == 0);
        run_finished();
      });
      fixed_jobs.push_back([&, c, s, seed] {
        for (size_t row : {2u, 3u}) {
          auto sc = scenario_for(columns[c], o, seed);
          sc.gains = row == 2 ? tuned_sac[c] : tuned_multi[c];
          slot(row, c, s).run = run_one_dof(sc);
          run_finished();
        }
      });
    }
  }
  // Per column: two learners, the frozen actor and two fixed-gain rows per seed, plus both grid
  // searches.
  if (o.on_runs_planned) {
    o.on_runs_planned(n_cols * (n_rows * n_seeds + sac_grid.size() + multi_grid.size()));
  }
  // Learners first (the long jobs), tuning alongside, fixed-gain evaluations after tuning.
  std::vector<std::function<void()>> first = learner_jobs;
  first.insert(first.end(), tuning_jobs.begin(), tuning_jobs.end());
  run_parallel(first, o.jobs);
  run_parallel(fixed_jobs, o.jobs);

  for (size_t row = 0; row < n_rows; ++row) {
    for (size_t c = 0; c < n_cols; ++c) {
      TableB1Cell cell;
      std::vector<double> nl, ml, rl, nw, mw, rw, as, cs;
      for (size_t s = 0; s < n_seeds; ++s) {
        const auto& out = slot(row, c, s);
        ++cell.runs;
        if (out.run.diverged) ++cell.diverged_runs;
        nl.push_back(out.run.last_window.nmse);
        ml.push_back(out.run.last_window.mse_rad2);
        rl.push_back(out.run.last_window.rms_interaction_torque_nm);
        nw.push_back(out.run.whole_run.nmse);
        mw.push_back(out.run.whole_run.mse_rad2);
        rw.push_back(out.run.whole_run.rms_interaction_torque_nm);
        if (out.actor_s) as.push_back(*out.actor_s);
        if (out.critic_s) cs.push_back(*out.critic_s);
        if (out.actor_s && (row == 1 || out.critic_s)) ++cell.converged_runs;
      }
      cell.nmse_last_by_seed = nl;
      cell.rms_interaction_last_by_seed_nm = rl;
      cell.nmse_last = stat_of(nl);
      cell.mse_last_rad2 = stat_of(ml);
      cell.rms_interaction_last_nm = stat_of(rl);
      cell.nmse_whole = stat_of(nw);
      cell.mse_whole_rad2 = stat_of(mw);
      cell.rms_interaction_whole_nm = stat_of(rw);
      cell.actor_convergence_s = stat_of(as);
      cell.critic_convergence_s = stat_of(cs);
      if (row == 2) cell.tuned_gains = tuned_sac[c];
      if (row == 3) cell.tuned_gains = tuned_multi[c];
      result.cells[result.rows[row]][columns[c].name] = cell;
    }
  }
  for (size_t c = 0; c < n_cols; ++c) {
    for (size_t row : {0u, 1u}) {
      auto& out = slot(row, c, 0);
      LearnerRecording rec{std::move(out.run), std::move(out.actor_loss), std::move(out.critic_loss),
                           out.actor_s, out.critic_s};
      (row == 0 ? result.continuous_recordings : result.discrete_recordings)[columns[c].name] =
          std::move(rec);
    }
  }
  result.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

namespace {

plot::Series loss_series(const std::string& label, const std::vector<learning::LossSample>& loss,
                         bool moving_average, double window_s) {
  plot::Series s;
  s.label = label;
  const auto avg = moving_average ? learning::trailing_moving_average(loss, window_s) : std::vector<double>{};
  for (size_t i = 0; i < loss.size(); ++i) {
    s.x.push_back(loss[i].time_s);
    s.y.push_back(moving_average ? avg[i] : loss[i].value);
  }
  if (!moving_average) s.line_width = 1.0;
  return s;
}

std::vector<plot::Marker> convergence_marker(const std::optional<double>& t) {
  if (!t) return {};
  char label[64];
  std::snprintf(label, sizeof label, "converged %.1f s", *t);
  return {{*t, label}};
}

}  // namespace

std::vector<std::string> write_table_b1_figures(const TableB1Result& result,
                                                const std::string& directory) {
  std::filesystem::create_directories(directory);
  std::vector<std::string> written;
  for (const auto& column : result.columns) {
    const auto& cont = result.continuous_recordings.at(column);
    const auto& disc = result.discrete_recordings.at(column);
    {
      plot::Figure f;
      const double window_s = result.convergence.window_s;
      char title_window[32];
      std::snprintf(title_window, sizeof title_window, "%g s", window_s);
      f.title = "Learning curves, " + column + " (seed 1; moving average over " + title_window + ")";
      plot::Panel actor{"Actor loss  -Q(s, mu(s))", "time (s)", "loss", {}, convergence_marker(cont.actor_converged_s), {}, false};
      actor.series.push_back(loss_series("actor loss", cont.actor_loss, false, window_s));
      actor.series.push_back(loss_series("moving average", cont.actor_loss, true, window_s));
      plot::Panel critic{"Critic loss (TD error^2)", "time (s)", "loss", {}, convergence_marker(cont.critic_converged_s), {}, true};
      critic.series.push_back(loss_series("critic loss", cont.critic_loss, false, window_s));
      critic.series.push_back(loss_series("moving average", cont.critic_loss, true, window_s));
      plot::Panel td{"Discrete baseline: tabular TD error^2", "time (s)", "loss", {}, convergence_marker(disc.actor_converged_s), {}, true};
      td.series.push_back(loss_series("moving average", disc.actor_loss, true, window_s));
      f.panels = {actor, critic, td};
      const std::string path = directory + "/learning_curves_" + column + ".png";
      plot::write_png(f, path);
      written.push_back(path);
    }
    {
      plot::Figure f;
      f.title = "Coefficients over time, " + column + " (seed 1)";
      plot::Panel alpha{"Sensitivity amplification factor alpha", "time (s)", "alpha", {}, {}, {}, false};
      plot::Panel pd{"Auxiliary PD gains (continuous)", "time (s)", "gain", {}, {}, {}, false};
      plot::Series ca{"continuous alpha", {}, {}, {}, 1.0, false}, da{"discrete alpha", {}, {}, {}, 1.0, false};
      plot::Series cp{"P (N m/rad)", {}, {}, {}, 1.0, false}, cd{"D x 10 (N m s/rad)", {}, {}, {}, 1.0, false};
      for (size_t k = 0; k < cont.run.trace.size(); k += 10) {
        const auto& s = cont.run.trace[k];
        ca.x.push_back(s.time_s); ca.y.push_back(s.alpha);
        cp.x.push_back(s.time_s); cp.y.push_back(s.p);
        cd.x.push_back(s.time_s); cd.y.push_back(10 * s.d);
      }
      for (size_t k = 0; k < disc.run.trace.size(); k += 10) {
        da.x.push_back(disc.run.trace[k].time_s);
        da.y.push_back(disc.run.trace[k].alpha);
      }
      alpha.series = {ca, da};
      pd.series = {cp, cd};
      f.panels = {alpha, pd};
      const std::string path = directory + "/gains_" + column + ".png";
      plot::write_png(f, path);
      written.push_back(path);
    }
    {
      plot::Figure f;
      f.title = "Tracking in the last 10 s, " + column + " (seed 1): continuous vs discrete";
      plot::Panel angle{"Joint angle", "time (s)", "angle (rad)", {}, {}, {}, false};
      plot::Panel torque{"Interaction torque", "time (s)", "torque (N m)", {}, {}, {}, false};
      plot::Series pilot{"pilot", {}, {}, {}, 2.0, false}, ce{"exo, continuous", {}, {}, {}, 1.2, false},
          de{"exo, discrete", {}, {}, {}, 1.2, true};
      plot::Series ct{"continuous", {}, {}, {}, 1.0, false}, dt{"discrete", {}, {}, {}, 1.0, false};
      const double t0 = cont.run.sim_seconds - 10.0;
      for (const auto& s : cont.run.trace) {
        if (s.time_s < t0) continue;
        pilot.x.push_back(s.time_s); pilot.y.push_back(s.pilot_position);
        ce.x.push_back(s.time_s); ce.y.push_back(s.exo_position);
        ct.x.push_back(s.time_s); ct.y.push_back(s.interaction_torque);
      }
      for (const auto& s : disc.run.trace) {
        if (s.time_s < t0) continue;
        de.x.push_back(s.time_s); de.y.push_back(s.exo_position);
        dt.x.push_back(s.time_s); dt.y.push_back(s.interaction_torque);
      }
      angle.series = {pilot, ce, de};
      torque.series = {ct, dt};
      f.panels = {angle, torque};
      const std::string path = directory + "/tracking_" + column + ".png";
      plot::write_png(f, path);
      written.push_back(path);
    }
  }
  return written;
}

}  // namespace exo::sim
