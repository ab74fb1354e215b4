#include "run_command.hpp"

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli_error.hpp"
#include "controller/default_gains.hpp"
#include "controller/embedded_agents.hpp"
#include "estimation/absolute_encoder.hpp"
#include "hualex_run_command.hpp"
#include "io/csv_writer.hpp"
#include "learner_options.hpp"
#include "learning/presets.hpp"
#include "one_dof_plots.hpp"
#include "one_dof_simulation.hpp"

namespace exo::sim {
namespace {

struct RunOptions {
  std::string plant = "1dof";
  std::string pilot = "sine";
  std::string controller = "multi";
  std::optional<double> alpha, p, d;
  double model_error = 0.0;
  double duration_s = 20.0;
  uint64_t seed = 1;
  bool json = false;
  std::string stability_check = "report";
  int encoder_bits = 0;  // 0: the plant's (1dof 17, hualex 19)
  double feasibility_weight = 0.0;
  std::string csv_path, plot_path;
  double amplitude = 0.5, frequency = 1.0, variability = 0.03;
};

// Defaults per controller: what `--controller X` means without gain flags.
void write_csv(const OneDofRunResult& run, const std::string& path) {
  io::CsvWriter csv(path, {"time_s", "pilot_angle_rad", "pilot_velocity_rad_s",
                           "predicted_pilot_angle_rad", "exo_angle_rad", "exo_velocity_rad_s",
                           "estimated_angle_rad", "estimated_velocity_rad_s",
                           "estimated_acceleration_rad_s2", "actuator_torque_nm", "sac_torque_nm",
                           "pd_torque_nm", "interaction_torque_nm", "alpha", "p", "d"});
  for (const auto& s : run.trace) {
    csv.row({s.time_s, s.pilot_position, s.pilot_velocity, s.predicted_position, s.exo_position,
             s.exo_velocity, s.estimated_position, s.estimated_velocity, s.estimated_acceleration,
             s.actuator_torque, s.sac_torque, s.pd_torque, s.interaction_torque, s.alpha, s.p, s.d});
  }
  csv.flush();
}

nlohmann::json summary_json(const metrics::TrackingSummary& s) {
  return {{"mse_rad2", s.mse_rad2},
          {"nmse", s.nmse},
          {"rms_interaction_torque_nm", s.rms_interaction_torque_nm},
          {"max_abs_torque_nm", s.max_abs_torque_nm}};
}

}  // namespace

int run_command(int argc, char** argv) {
  CLI::App app{"Run one in-process simulation of the 1-DOF rig or of HUALEX and print its tracking "
               "metrics.",
               "exo-sim run"};
  RunOptions o;
  HualexRunOptions hualex;
  app.add_option("--plant", o.plant, "plant model: 1dof (the rig) or hualex (two legs)")
      ->check(CLI::IsMember({"1dof", "hualex"}))
      ->default_str("1dof");
  auto* pilot_option =
      app.add_option("--pilot", o.pilot,
                     "1dof: pilot motion sine (0.5 rad, 1 Hz) or variable; hualex: pilot A, B or C")
          ->check(CLI::IsMember({"sine", "variable", "A", "B", "C", "a", "b", "c"}))
          ->default_str("sine (1dof), B (hualex)");
  auto* terrain_option =
      app.add_option("--terrain", hualex.terrain, "hualex only: flat, slope or stairs")
          ->check(CLI::IsMember({"flat", "slope", "stairs"}))
          ->default_str("flat");
  app.add_flag("--learn", hualex.learn,
               "an actor-critic agent learns (alpha, P, D) online from random weights (hualex: one "
               "agent for all four joints that sees each joint's identity, as exo-learner)");
  auto* updates_option =
      app.add_option("--updates-per-step", hualex.updates_per_step,
                     "--learn: actor-critic updates per 10 ms RL step")
          ->check(CLI::Range(0, 100))
          ->default_str(std::to_string(learning::kOneDofUpdatesPerRlStep) + " (1dof), " +
                        std::to_string(kHualexUpdatesPerRlStep) + " (hualex)");
  auto* learner_set_option = app.add_option(
      "--learner-set", hualex.learner_settings,
      "--learn: change one setting of the plant's learner preset, FIELD=VALUE (repeatable; the "
      "last of a field wins; as exo-learner's --learner-set; the JSON's learner_settings lists "
      "the changes); the fields: " +
          learning::ddpg_setting_list());
  app.add_option("--controller", o.controller, "none | sac | pd | multi (SAC + PD)")
      ->check(CLI::IsMember({"none", "sac", "pd", "multi"}))
      ->default_str("multi");
  app.add_option("--alpha", o.alpha, "sensitivity amplification factor (>= 1)")
      ->check(CLI::Range(1.0, 100.0));
  app.add_option("--p", o.p, "auxiliary PD stiffness, N m/rad")->check(CLI::Range(0.0, 1000.0));
  app.add_option("--d", o.d, "auxiliary PD damping, N m s/rad")->check(CLI::Range(0.0, 100.0));
  auto* model_error_option =
      app.add_option("--model-error", o.model_error,
                     "true J, B, m (hualex: link masses and inertias) are (1 + E) x the identified "
                     "ones, E in [0, 1]")
          ->check(CLI::Range(0.0, 1.0))
          ->default_str("0 (1dof), 0.1 (hualex)");
  app.add_option("--duration", o.duration_s, "simulated seconds")
      ->check(CLI::Range(0.01, 3600.0))
      ->default_str("20");
  app.add_option("--seed", o.seed, "seed of the pilot's variability (hualex: and of the learner)")
      ->default_str("1");
  auto* amplitude_option =
      app.add_option("--amplitude", o.amplitude, "1dof only: pilot amplitude, rad")
          ->check(CLI::Range(0.01, 1.4))
          ->default_str("0.5");
  auto* frequency_option =
      app.add_option("--frequency", o.frequency, "1dof only: sine frequency, Hz")
          ->check(CLI::Range(0.05, 5.0))
          ->default_str("1");
  auto* variability_option =
      app.add_option("--variability", o.variability,
                     "1dof only: pilot's deviation from the prediction (relative amplitude/phase)")
          ->check(CLI::Range(0.0, 0.3))
          ->default_str("0.03");
  auto* stability_option =
      app.add_option("--stability-check", o.stability_check,
                     "1dof only: the small-gain check of the learner's gains: report (the paper's "
                     "experiments explore the whole box) | enforce (violated: the --alpha/--p/--d "
                     "defaults) | project (violated: the gains nearest the choice, on the way from "
                     "the defaults, that pass), as exo-controller's stability_check")
          ->check(CLI::IsMember({"report", "enforce", "project"}))
          ->default_str("report");
  auto* feasibility_option =
      app.add_option("--feasibility-weight", o.feasibility_weight,
                     "1dof --learn only: weight of the actor's feasibility term, the distance of "
                     "its gains from their stability projection (onto the --alpha/--p/--d "
                     "defaults); 0 off, as exo-learner's feasibility_weight")
          ->check(CLI::Range(0.0, 1000.0))
          ->default_str("0");
  app.add_option("--encoder-bits", o.encoder_bits,
                 "the joint encoders' resolution, bits per revolution (default: the plant's, 1dof "
                 "17, hualex 19; the CAN feedback frames carry up to 19)")
      ->check(CLI::Range(estimation::kMinEncoderBits, estimation::kMaxEncoderBits));
  auto* can_link_option = app.add_flag(
      "--can-link", hualex.can_link,
      "hualex only: run the distributed system's CAN link as the lock-step cluster does (the "
      "plantar frames at 100 Hz, one sample late; the torque as the command frame carries it, "
      "0.01 N m): a lock-step exo-demo run equals this one bit for bit; encoders of up to 19 bits");
  app.add_flag("--json", o.json, "print one JSON object on stdout");
  app.add_option("--csv", o.csv_path, "write the time series to this CSV file");
  app.add_option("--plot", o.plot_path, "write pilot vs exo angle and torques to this PNG file");

  if (!parse_command_line(app, argc, argv)) return 0;

  if (learner_set_option->count() > 0 && !hualex.learn) {
    throw UsageError("--learner-set applies to --learn runs only");
  }
  if (o.plant == "hualex") {
    for (const auto* only_1dof : {amplitude_option, frequency_option, variability_option,
                                  stability_option, feasibility_option}) {
      if (only_1dof->count() > 0) {
        throw UsageError(only_1dof->get_name() + " applies to --plant 1dof only");
      }
    }
    if (pilot_option->count() == 0) o.pilot = "B";
    if (o.pilot == "sine" || o.pilot == "variable") {
      throw UsageError("--pilot " + o.pilot + " is a 1dof pilot; --plant hualex takes A, B or C");
    }
    hualex.pilot = o.pilot;
    hualex.controller = o.controller;
    hualex.alpha = o.alpha;
    hualex.p = o.p;
    hualex.d = o.d;
    hualex.model_error = model_error_option->count() > 0 ? o.model_error : 0.1;
    hualex.duration_s = o.duration_s;
    hualex.seed = o.seed;
    if (o.encoder_bits != 0) hualex.encoder_bits = o.encoder_bits;
    hualex.json = o.json;
    hualex.csv_path = o.csv_path;
    hualex.plot_path = o.plot_path;
    return run_hualex_command(hualex);
  }
  for (const auto* only_hualex : {terrain_option, can_link_option}) {
    if (only_hualex->count() > 0) {
      throw UsageError(only_hualex->get_name() + " applies to --plant hualex only");
    }
  }
  if (hualex.learn && o.controller != "multi") {
    throw UsageError("--learn adapts SAC + PD gains: use it with --controller multi");
  }
  if (updates_option->count() > 0 && !hualex.learn) {
    throw UsageError("--updates-per-step applies to --learn runs only");
  }
  if (feasibility_option->count() > 0 && !hualex.learn) {
    throw UsageError("--feasibility-weight applies to --learn runs only");
  }
  const int updates_per_step =
      updates_option->count() > 0 ? hualex.updates_per_step : learning::kOneDofUpdatesPerRlStep;
  if (o.pilot != "sine" && o.pilot != "variable") {
    throw UsageError("--pilot " + o.pilot + " is a HUALEX pilot; --plant 1dof takes sine or variable");
  }

  try {
    if (!o.csv_path.empty()) io::require_writable(o.csv_path);
    if (!o.plot_path.empty()) io::require_writable(o.plot_path);
  } catch (const std::exception& e) {
    throw UsageError(e.what());
  }

  OneDofScenario sc;
  sc.controller = control::parse_controller_mode(o.controller.c_str());
  sc.gains = controller::one_dof_default_gains(sc.controller);
  if (o.alpha) sc.gains.alpha = *o.alpha;
  if (o.p) sc.gains.p = *o.p;
  if (o.d) sc.gains.d = *o.d;
  sc.model_error = o.model_error;
  if (o.encoder_bits == 0) o.encoder_bits = estimation::kEncoderBits;  // the rig's
  sc.estimator.encoder_bits = o.encoder_bits;
  sc.duration_s = o.duration_s;
  sc.pilot.pattern = parse_pilot_pattern(o.pilot);
  sc.pilot.seed = o.seed;
  sc.pilot.amplitude_rad = o.amplitude;
  sc.pilot.frequency_hz = o.frequency;
  sc.pilot.variability = o.variability;
  sc.stability_check =
      *controller::stability_check_from_name(o.stability_check);  // CLI::IsMember above

  // The learner is Table B1's continuous one: the shared 1-DOF preset, seeded like the pilot.
  std::unique_ptr<learning::DdpgAgent> learner;
  std::unique_ptr<controller::DdpgRlAgent> agent;
  if (hualex.learn) {
    learning::DdpgConfig config = learning::one_dof_ddpg_config(o.seed);
    apply_learner_settings(config, hualex.learner_settings);
    config.feasibility_weight = o.feasibility_weight;
    learner = std::make_unique<learning::DdpgAgent>(config);
    if (o.feasibility_weight > 0.0) {
      try {
        learner->set_action_projector(one_dof_stability_projector(sc));
      } catch (const std::invalid_argument& e) {
        throw UsageError(std::string("--feasibility-weight: ") + e.what());
      }
    }
    agent = std::make_unique<controller::DdpgRlAgent>(*learner, updates_per_step);
  }
  const auto wall_start = std::chrono::steady_clock::now();
  const bool want_trace = !o.csv_path.empty() || !o.plot_path.empty();
  OneDofRunResult run = run_one_dof(sc, agent.get(), want_trace);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

  if (!o.csv_path.empty()) write_csv(run, o.csv_path);
  if (!o.plot_path.empty()) {
    char title[160];
    std::snprintf(title, sizeof title, "1-DOF rig, %s pilot, controller %s (alpha %.2g, P %.3g, D %.3g), model error %.0f %%",
                  o.pilot.c_str(), o.controller.c_str(), sc.gains.alpha, sc.gains.p, sc.gains.d,
                  100 * o.model_error);
    // A learning run is drawn beside the same scenario with the default gains (same pilot and
    // seed; in process, so it costs one more run of the same length).
    std::optional<OneDofRunResult> baseline;
    if (hualex.learn) baseline = run_one_dof(sc, nullptr, true);
    write_one_dof_plot(run, title, o.plot_path, baseline ? &*baseline : nullptr);
  }

  nlohmann::json j = summary_json(run.whole_run);
  j["plant"] = o.plant;
  j["pilot"] = o.pilot;
  j["controller"] = o.controller;
  j["alpha"] = sc.gains.alpha;
  j["p"] = sc.gains.p;
  j["d"] = sc.gains.d;
  j["model_error"] = o.model_error;
  j["seed"] = o.seed;
  j["encoder_bits"] = o.encoder_bits;
  j["learn"] = hualex.learn;
  if (learner) {
    j["updates"] = learner->update_count();
    j["learner_settings"] =
        learner_settings_json(learning::one_dof_ddpg_config(o.seed), learner->config());
  }
  j["last_10s"] = summary_json(run.last_window);
  j["sim_seconds"] = run.sim_seconds;
  j["steps"] = run.steps;
  j["saturated_steps"] = run.saturations;
  j["diverged"] = run.diverged;
  j["stability_check"] = o.stability_check;
  j["stability_violations"] = run.stability_violations;
  j["stability_projections"] = run.stability_projections;
  if (hualex.learn) j["feasibility_weight"] = o.feasibility_weight;
  j["wall_seconds"] = wall;
  if (o.json) {
    std::cout << j.dump() << std::endl;
  } else {
    std::printf("%s pilot, controller %s, alpha %.3g P %.3g D %.3g, model error %.0f %%, %.1f s\n",
                o.pilot.c_str(), o.controller.c_str(), sc.gains.alpha, sc.gains.p, sc.gains.d,
                100 * o.model_error, run.sim_seconds);
    std::printf("  MSE %.3g rad^2   nMSE %.4f   RMS interaction torque %.3f N m   max |torque| %.2f N m\n",
                run.whole_run.mse_rad2, run.whole_run.nmse, run.whole_run.rms_interaction_torque_nm,
                run.whole_run.max_abs_torque_nm);
    std::printf("  last 10 s: nMSE %.4f, RMS interaction torque %.3f N m; %lu steps in %.3f s wall%s\n",
                run.last_window.nmse, run.last_window.rms_interaction_torque_nm,
                static_cast<unsigned long>(run.steps), wall, run.diverged ? "  DIVERGED" : "");
  }
  return run.diverged ? 1 : 0;
}

}  // namespace exo::sim
