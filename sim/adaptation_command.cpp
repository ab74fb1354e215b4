#include "adaptation_command.hpp"

#include <cstdio>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

#include "adaptation_experiment.hpp"
#include "cli_error.hpp"
#include "learner_options.hpp"
#include "progress_reporter.hpp"

namespace exo::sim {

int adaptation_command(int argc, char** argv) {
  CLI::App app{
      "Adaptation on HUALEX: the walking conditions change (model error 0 -> 20 %, a 10 kg "
      "payload, cadence +30 %, pilot B -> C); compared over the 30 s after each change: fixed "
      "gains tuned before it, the learner continuing online, the learner frozen at the change, "
      "fixed gains re-tuned after it (the oracle).",
      "exo-sim experiment adaptation"};
  AdaptationOptions o;
  bool json = false;
  std::string out_dir;
  app.add_flag("--json", json, "print one JSON object instead of the markdown table");
  app.add_option("--out", out_dir, "write the figures (PNG) into this directory");
  app.add_option("--seed", o.first_seed, "first seed (learner and walks); seeds N .. N + K - 1")
      ->check(CLI::Range(uint64_t{1}, uint64_t{1000000}))
      ->default_str("1");
  app.add_option("--seeds", o.seeds, "number of seeds")
      ->check(CLI::Range(1, 100))
      ->default_str("5");
  app.add_option("--before", o.before_s, "seconds the learner walks the before condition")
      ->check(CLI::Range(1.0, 3600.0))
      ->default_str("60");
  app.add_option("--after", o.after_s, "seconds scored after the change")
      ->check(CLI::Range(1.0, 3600.0))
      ->default_str("30");
  app.add_option("--jobs", o.jobs, "parallel runs (0: one per core)")
      ->check(CLI::Range(0, 64))
      ->default_str("0");
  app.add_option("--updates-per-step", o.updates_per_step, "actor-critic updates per 10 ms RL step")
      ->check(CLI::Range(0, 100))
      ->default_str(std::to_string(kHualexUpdatesPerRlStep));
  add_learner_options(app, o.reward_k1, o.reward_k2, o.learner_settings,
                      "the score is the position nMSE whatever the weights",
                      "as table-c1's; the tuning grid must stay inside the action box it leaves");
  if (!parse_command_line(app, argc, argv)) return 0;
  // A bad setting, or a grid the changed action box no longer holds, is a usage error before
  // anything runs.
  try {
    o.validate();
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  if (!out_dir.empty()) create_output_directory(out_dir);
  o.record_first_seed = !out_dir.empty();
  // Progress on stderr only: stdout is the table or the JSON.
  std::unique_ptr<ProgressReporter> progress;
  o.on_runs_planned = [&progress](std::size_t total) {
    progress = std::make_unique<ProgressReporter>("adaptation", total);
  };
  o.on_run_finished = [&progress] {
    if (progress) progress->advance();
  };
  const AdaptationResult result = run_adaptation(o);
  if (progress) progress->finish();
  if (!out_dir.empty()) {
    for (const auto& path : write_adaptation_figures(result, out_dir))
      std::fprintf(stderr, "wrote %s\n", path.c_str());
  }
  if (json) {
    std::cout << adaptation_json(result).dump() << std::endl;
  } else {
    print_adaptation_markdown(result, stdout);
  }
  return 0;
}

}  // namespace exo::sim
