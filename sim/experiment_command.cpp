#include "experiment_command.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "adaptation_command.hpp"
#include "cli_error.hpp"
#include "progress_reporter.hpp"
#include "table_b1.hpp"
#include "table_c1_command.hpp"

namespace exo::sim {
namespace {

nlohmann::json cell_json(const TableB1Cell& c) {
  nlohmann::json j{{"nmse", c.nmse_last.mean},
                   {"nmse_std", c.nmse_last.std},
                   {"mse_rad2", c.mse_last_rad2.mean},
                   {"mse_rad2_std", c.mse_last_rad2.std},
                   {"rms_interaction_torque_nm", c.rms_interaction_last_nm.mean},
                   {"rms_interaction_torque_nm_std", c.rms_interaction_last_nm.std},
                   {"whole_run", {{"nmse", c.nmse_whole.mean},
                                  {"nmse_std", c.nmse_whole.std},
                                  {"mse_rad2", c.mse_whole_rad2.mean},
                                  {"rms_interaction_torque_nm", c.rms_interaction_whole_nm.mean}}},
                   {"runs", c.runs},
                   {"diverged_runs", c.diverged_runs}};
  if (c.tuned_gains) {
    j["tuned_gains"] = {{"alpha", c.tuned_gains->alpha}, {"p", c.tuned_gains->p}, {"d", c.tuned_gains->d}};
  } else {
    j["actor_convergence_s"] = c.actor_convergence_s.mean;
    j["critic_convergence_s"] = c.critic_convergence_s.mean;
    j["converged_runs"] = c.converged_runs;
  }
  return j;
}

// JSON numbers cannot be NaN: nlohmann writes null for them, which is what we want.
nlohmann::json table_json(const TableB1Result& r) {
  nlohmann::json j;
  j["columns"] = r.columns;
  j["score"] = "nmse, mse_rad2 and rms_interaction_torque_nm over the last 10 s of each 60 s online "
               "run (whole_run: over all of it); mean and sample std over the seeds";
  for (const auto& [row, cols] : r.cells) {
    for (const auto& [col, cell] : cols) j["rows"][row][col] = cell_json(cell);
  }
  std::vector<double> actor, critic;
  for (const auto& [col, cell] : r.cells.at("continuous")) {
    if (std::isfinite(cell.actor_convergence_s.mean)) actor.push_back(cell.actor_convergence_s.mean);
    if (std::isfinite(cell.critic_convergence_s.mean)) critic.push_back(cell.critic_convergence_s.mean);
  }
  auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return v.empty() ? NAN : s / static_cast<double>(v.size());
  };
  char definition[160];
  std::snprintf(definition, sizeof definition,
                "moving average (%g s) stays within %g %% of its final value for at least %g s",
                r.convergence.window_s, 100.0 * r.convergence.tolerance_fraction, r.convergence.min_hold_s);
  j["convergence"] = {{"actor_s", mean(actor)}, {"critic_s", mean(critic)}, {"definition", definition}};
  j["paper"] = table_b1_paper();
  j["paper_convergence"] = {{"actor_s", "20-24"}, {"critic_s", "3.5-10"}};
  j["wall_seconds"] = r.wall_seconds;
  return j;
}

void print_markdown(const TableB1Result& r, std::FILE* out) {
  const auto& paper = table_b1_paper();
  std::fprintf(out, "nMSE over the last 10 s of a 60 s online run (mean +- std over seeds; paper in brackets)\n\n");
  std::fprintf(out, "| row |");
  for (const auto& c : r.columns) std::fprintf(out, " %s |", c.c_str());
  std::fprintf(out, "\n|---|");
  for (size_t i = 0; i < r.columns.size(); ++i) std::fprintf(out, "---|");
  std::fprintf(out, "\n");
  for (const auto& row : r.rows) {
    std::fprintf(out, "| %s |", row.c_str());
    for (const auto& col : r.columns) {
      const auto& cell = r.cells.at(row).at(col);
      std::fprintf(out, " %.4f +- %.4f", cell.nmse_last.mean, cell.nmse_last.std);
      if (paper.count(row)) std::fprintf(out, " (%.3f)", paper.at(row).at(col));
      if (cell.tuned_gains) {
        std::fprintf(out, " [a %.2g P %.3g D %.2g]", cell.tuned_gains->alpha, cell.tuned_gains->p,
                     cell.tuned_gains->d);
      }
      std::fprintf(out, " |");
    }
    std::fprintf(out, "\n");
  }
  std::fprintf(out, "\nRMS interaction torque over the last 10 s (N m)\n\n| row |");
  for (const auto& c : r.columns) std::fprintf(out, " %s |", c.c_str());
  std::fprintf(out, "\n|---|");
  for (size_t i = 0; i < r.columns.size(); ++i) std::fprintf(out, "---|");
  std::fprintf(out, "\n");
  for (const auto& row : r.rows) {
    std::fprintf(out, "| %s |", row.c_str());
    for (const auto& col : r.columns) {
      const auto& cell = r.cells.at(row).at(col);
      std::fprintf(out, " %.3f +- %.3f |", cell.rms_interaction_last_nm.mean, cell.rms_interaction_last_nm.std);
    }
    std::fprintf(out, "\n");
  }
  std::fprintf(out,
               "\nConvergence of the continuous learner (s; paper: actor ~20-24, critic ~3.5-10; %g s moving "
               "average within %g %% of its final value for >= %g s)\n\n",
               r.convergence.window_s, 100.0 * r.convergence.tolerance_fraction, r.convergence.min_hold_s);
  for (const auto& col : r.columns) {
    const auto& cell = r.cells.at("continuous").at(col);
    std::fprintf(out, "- %s: actor %.1f +- %.1f s, critic %.1f +- %.1f s (%d of %d runs converged)\n",
                 col.c_str(), cell.actor_convergence_s.mean, cell.actor_convergence_s.std,
                 cell.critic_convergence_s.mean, cell.critic_convergence_s.std, cell.converged_runs,
                 cell.runs);
  }
  std::fprintf(out, "\nwall time %.1f s\n", r.wall_seconds);
}

int table_b1_command(int argc, char** argv) {
  CLI::App app{"The seed's Table B1 on the 1-DOF rig: continuous actor-critic vs discrete "
               "tabular learning vs tuned fixed gains.",
               "exo-sim experiment table-b1"};
  TableB1Options o;
  bool json = false;
  std::string out_dir;
  app.add_flag("--json", json, "print one JSON object instead of the markdown table");
  app.add_option("--out", out_dir, "write the figures (PNG) into this directory");
  app.add_option("--seeds", o.seeds, "seeds per cell")->check(CLI::Range(1, 100))->default_str("5");
  app.add_option("--duration", o.duration_s, "seconds per online run")
      ->check(CLI::Range(11.0, 3600.0))
      ->default_str("60");
  app.add_option("--jobs", o.jobs, "parallel runs (0: one per core)")->check(CLI::Range(0, 64))->default_str("0");
  app.add_option("--updates-per-step", o.updates_per_step, "actor-critic updates per 10 ms RL step")
      ->check(CLI::Range(0, 100))
      ->default_str("4");
  std::vector<std::string> column_names;
  for (const auto& c : table_b1_columns()) column_names.push_back(c.name);
  app.add_option("--column", o.only_columns, "run only this scenario (repeatable; default: all four)")
      ->check(CLI::IsMember(column_names));
  if (!parse_command_line(app, argc, argv)) return 0;
  if (!out_dir.empty()) create_output_directory(out_dir);
  // Progress on stderr only: stdout is the table or the JSON.
  std::unique_ptr<ProgressReporter> progress;
  o.on_runs_planned = [&progress](std::size_t total) {
    progress = std::make_unique<ProgressReporter>("table-b1", total);
  };
  o.on_run_finished = [&progress] {
    if (progress) progress->advance();
  };
  const auto result = run_table_b1(o);
  if (progress) progress->finish();
  if (!out_dir.empty()) {
    for (const auto& path : write_table_b1_figures(result, out_dir)) {
      std::fprintf(stderr, "wrote %s\n", path.c_str());
    }
  }
  if (json) {
    std::cout << table_json(result).dump() << std::endl;
  } else {
    print_markdown(result, stdout);
  }
  return 0;
}

}  // namespace

int experiment_command(int argc, char** argv) {
  if (argc < 2) throw UsageError("missing experiment: table-b1, table-c1 or adaptation");
  const std::string name = argv[1];
  if (name == "-h" || name == "--help") {
    std::printf("usage: exo-sim experiment table-b1|table-c1|adaptation [--json] [--out DIR] ... (--help on each)\n");
    return 0;
  }
  if (name == "table-b1") return table_b1_command(argc - 1, argv + 1);
  if (name == "table-c1") return table_c1_command(argc - 1, argv + 1);
  if (name == "adaptation") return adaptation_command(argc - 1, argv + 1);
  throw UsageError("unknown experiment '" + name + "' (expected table-b1, table-c1 or adaptation)");
}

}  // namespace exo::sim
