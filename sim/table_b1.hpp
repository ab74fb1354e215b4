#pragma once
// The seed's Table B1, measured: continuous actor-critic vs the discrete tabular baseline vs tuned
// fixed gains, on the 1-DOF rig, four scenarios, several seeds, every run learning from scratch.
// Rows: continuous, discrete, sac and multi (tuned fixed gains), and frozen_actor: the control
// run of the continuous learner -- the same seed, initial actor and exploration noise, no
// updates -- that "it learns" has to beat.
#include <cstddef>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "learning/convergence.hpp"
#include "learning/ddpg_agent.hpp"
#include "learning/discrete_q.hpp"
#include "learning/presets.hpp"
#include "one_dof_simulation.hpp"

namespace exo::sim {

// The learners' settings for the 1-DOF rig (J 0.3 kg m^2, B 4 N m s/rad, m g l 9.8 N m, cuff
// 120 N m/rad and 3 N m s/rad): the continuous learner's are the shared preset
// (learning/presets.cpp, the distributed learner uses them too), the discrete baseline's are
// derived in table_b1.cpp.
learning::DiscreteQConfig table_b1_discrete_config();
// "Converged" (DESIGN.md) with the window the experiment uses (see table_b1.cpp for why).
learning::ConvergenceCriterion table_b1_convergence_criterion();

struct TableB1Options {
  int seeds = 5;
  double duration_s = 60.0;
  double score_window_s = 10.0;
  int jobs = 0;  // 0: all cores
  int updates_per_step = learning::kOneDofUpdatesPerRlStep;
  learning::DdpgConfig actor_critic = learning::one_dof_ddpg_config();
  learning::DiscreteQConfig discrete = table_b1_discrete_config();
  learning::ConvergenceCriterion convergence = table_b1_convergence_criterion();
  uint64_t tuning_seed = 1000;  // grid searches run on this seed, not on the scored ones
  // Empty: all four columns; else only these (by name, for quick checks and tests).
  std::vector<std::string> only_columns;
  // Progress (exo-sim prints it on stderr): on_runs_planned once with the number of simulation
  // runs the table needs, then on_run_finished after each, from the worker threads (so both
  // must be thread-safe). Unset: nothing is reported.
  std::function<void(std::size_t total_runs)> on_runs_planned;
  std::function<void()> on_run_finished;
};

struct Stat {
  double mean = 0.0, std = 0.0;
};

struct TableB1Cell {
  Stat nmse_last, mse_last_rad2, rms_interaction_last_nm;     // over the last score window
  Stat nmse_whole, mse_whole_rad2, rms_interaction_whole_nm;  // over the whole run
  std::optional<control::MultiControllerGains> tuned_gains;   // fixed-gain rows
  Stat actor_convergence_s, critic_convergence_s;             // learner rows (converged runs)
  // Per seed (seed 1 first), over the last score window: paired comparisons of two rows.
  std::vector<double> nmse_last_by_seed, rms_interaction_last_by_seed_nm;
  int converged_runs = 0;
  int runs = 0;
  int diverged_runs = 0;
};

// A seed-1 run of a learner, kept for the figures.
struct LearnerRecording {
  OneDofRunResult run;  // with trace
  std::vector<learning::LossSample> actor_loss, critic_loss;  // empty critic: discrete (TD loss)
  std::optional<double> actor_converged_s, critic_converged_s;
};

struct TableB1Result {
  std::vector<std::string> columns;
  std::vector<std::string> rows;
  std::map<std::string, std::map<std::string, TableB1Cell>> cells;  // row -> column -> cell
  std::map<std::string, LearnerRecording> continuous_recordings;    // column -> seed-1 run
  std::map<std::string, LearnerRecording> discrete_recordings;
  learning::ConvergenceCriterion convergence;  // the criterion the times were measured with
  double wall_seconds = 0.0;
};

struct TableB1Column {
  std::string name;
  PilotPattern pilot;
  double model_error;
};
const std::vector<TableB1Column>& table_b1_columns();

// The seed paper's values (nMSE), row -> column.
const std::map<std::string, std::map<std::string, double>>& table_b1_paper();

TableB1Result run_table_b1(const TableB1Options& options);

// Writes the figures into `directory` (created if missing); returns the files written.
std::vector<std::string> write_table_b1_figures(const TableB1Result& result,
                                                const std::string& directory);

}  // namespace exo::sim
