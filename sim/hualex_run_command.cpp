#include "hualex_run_command.hpp"

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "cli_error.hpp"
#include "hualex_plots.hpp"
#include "hualex_simulation.hpp"
#include "io/csv_writer.hpp"
#include "learner_options.hpp"
#include "metrics/tracking_metrics.hpp"

namespace exo::sim {
namespace {

nlohmann::json joint_json(const metrics::TrackingSummary& s) {
  return {{"mse_rad2", s.mse_rad2},
          {"nmse", s.nmse},
          {"rms_interaction_torque_nm", s.rms_interaction_torque_nm},
          {"max_abs_torque_nm", s.max_abs_torque_nm}};
}

void write_csv(const HualexRunResult& run, const std::string& path) {
  std::vector<std::string> header{"time_s"};
  const char* fields[] = {"pilot_rad", "exo_rad", "predicted_rad", "estimated_rad", "torque_nm",
                          "interaction_nm", "alpha", "p", "d"};
  for (const char* field : fields) {
    for (int j = 0; j < 4; ++j) header.push_back(std::string(control::hualex_joint_name(j)) + "_" + field);
  }
  for (const char* leg : {"left", "right"}) {
    header.push_back(std::string(leg) + "_true_stance");
    header.push_back(std::string(leg) + "_estimated_stance");
    header.push_back(std::string(leg) + "_stance_model_weight");
  }
  io::CsvWriter csv(path, header);
  std::vector<double> row;
  for (const auto& s : run.trace) {
    row.clear();
    row.push_back(s.time_s);
    for (const auto* a : {&s.pilot_rad, &s.exo_rad, &s.predicted_rad, &s.estimated_rad, &s.torque_nm,
                          &s.interaction_nm, &s.alpha, &s.p, &s.d}) {
      row.insert(row.end(), a->begin(), a->end());
    }
    for (size_t leg = 0; leg < 2; ++leg) {
      row.push_back(s.true_stance[leg] ? 1.0 : 0.0);
      row.push_back(s.estimated_stance[leg] ? 1.0 : 0.0);
      row.push_back(s.stance_weight[leg]);
    }
    csv.row(row);
  }
  csv.flush();
}

}  // namespace

int run_hualex_command(const HualexRunOptions& o) {
  try {
    if (!o.csv_path.empty()) io::require_writable(o.csv_path);
    if (!o.plot_path.empty()) io::require_writable(o.plot_path);
  } catch (const std::exception& e) {
    throw UsageError(e.what());
  }
  HualexScenario sc;
  sc.pilot = hualex::parse_pilot_id(o.pilot);
  sc.terrain = parse_hualex_terrain(o.terrain);
  sc.controller = control::parse_controller_mode(o.controller.c_str());
  for (int j = 0; j < 4; ++j) {
    auto& g = sc.gains[static_cast<size_t>(j)];
    g = hualex_default_gains(sc.controller, j);
    if (o.alpha) g.alpha = *o.alpha;
    if (o.p) g.p = *o.p;
    if (o.d) g.d = *o.d;
  }
  sc.plant.model_error = o.model_error;
  sc.plant.pilot_motion.seed = o.seed;
  sc.plant.sensor_seed = o.seed;
  sc.plant.encoder_bits = o.encoder_bits;
  sc.estimator.encoder_bits = o.encoder_bits;
  sc.duration_s = o.duration_s;
  sc.model_can_link = o.can_link;
  sc.updates_per_rl_step = o.updates_per_step;
  if (o.can_link && o.encoder_bits > estimation::kFeedbackTickBits) {
    throw UsageError("--can-link: the CAN feedback frames carry encoders of up to " +
                     std::to_string(estimation::kFeedbackTickBits) + " bits, not --encoder-bits " +
                     std::to_string(o.encoder_bits));
  }
  if (o.learn && sc.controller != control::ControllerMode::kMulti) {
    throw UsageError("--learn adapts SAC + PD gains: use it with --controller multi");
  }

  const HualexAssets assets = HualexAssets::load(find_deploy_dir());
  // wall_seconds is the run's alone (not the URDF and the LWR fit): sim_seconds / wall_seconds is
  // the speed `deploy/exo bench` reports.
  const auto wall_start = std::chrono::steady_clock::now();
  std::unique_ptr<learning::DdpgAgent> agent;
  const learning::DdpgConfig preset = hualex_ddpg_config(o.seed);
  learning::DdpgConfig learner_config = preset;
  apply_learner_settings(learner_config, o.learner_settings);
  if (o.learn) agent = std::make_unique<learning::DdpgAgent>(learner_config);
  const bool want_trace = !o.csv_path.empty() || !o.plot_path.empty();
  const HualexRunResult run = run_hualex(assets, sc, agent.get(), want_trace);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

  if (!o.csv_path.empty()) write_csv(run, o.csv_path);
  if (!o.plot_path.empty()) {
    char title[200];
    std::snprintf(title, sizeof title, "HUALEX, pilot %s, %s, controller %s%s, model error %.0f %%",
                  o.pilot.c_str(), o.terrain.c_str(), o.controller.c_str(), o.learn ? " (learning)" : "",
                  100 * o.model_error);
    write_hualex_tracking_plot(run, title, std::max(0.0, run.sim_seconds - 10.0), run.sim_seconds,
                               o.plot_path);
  }

  nlohmann::json j;
  j["plant"] = "hualex";
  j["pilot"] = hualex::pilot_label(sc.pilot);
  j["terrain"] = o.terrain;
  j["controller"] = o.controller;
  j["learn"] = o.learn;
  j["model_error"] = o.model_error;
  j["seed"] = o.seed;
  j["encoder_bits"] = o.encoder_bits;
  j["can_link"] = o.can_link;
  for (int k = 0; k < 4; ++k) {
    const auto jk = static_cast<size_t>(k);
    const char* name = control::hualex_joint_name(k);
    j["joints"][name] = joint_json(run.whole_run[jk]);
    j["joints"][name]["last_10s"] = joint_json(run.last_window[jk]);
    if (!o.learn) {
      j["joints"][name]["gains"] = {{"alpha", sc.gains[jk].alpha}, {"p", sc.gains[jk].p}, {"d", sc.gains[jk].d}};
    }
  }
  j["rms_interaction_torque_nm"] = metrics::rms_interaction_over_joints(run.whole_run);
  j["phase_agreement"] = {{"left", run.phase_agreement[0]}, {"right", run.phase_agreement[1]}};
  if (agent) {
    const auto actor_s = learning::convergence_time_s(hualex_actor_loss(*agent));
    const auto critic_s = learning::convergence_time_s(hualex_critic_loss(*agent));
    j["actor_s"] = actor_s ? nlohmann::json(*actor_s) : nlohmann::json();
    j["critic_s"] = critic_s ? nlohmann::json(*critic_s) : nlohmann::json();
    j["updates"] = agent->update_count();
    // As table-c1's --learners (the preset's default: the joint's identity as a 4th state).
    j["learners"] = agent->config().state_dim == 4 ? "joint-identity" : "shared";
    j["learner_settings"] = learner_settings_json(preset, learner_config);
    j["mean_reward"] = run.mean_reward;
  }
  j["saturated_steps"] = run.controller.saturations;  // the actuators' range or rate
  j["rate_limited_steps"] = run.controller.rate_limited;
  j["supervisor_torque_clips"] = run.supervisor_torque_clips;
  j["supervisor_rate_clips"] = run.supervisor_rate_clips;
  if (agent) j["limited_transitions"] = run.limited_transitions;
  j["phase_changes"] = run.controller.phase_changes;
  j["sim_seconds"] = run.sim_seconds;
  j["steps"] = run.steps;
  j["diverged"] = run.diverged;
  j["wall_seconds"] = wall;
  if (o.json) {
    std::cout << j.dump() << std::endl;
  } else {
    std::printf("HUALEX pilot %s, %s, controller %s%s, model error %.0f %%, %.1f s%s\n",
                hualex::pilot_label(sc.pilot), o.terrain.c_str(), o.controller.c_str(),
                o.learn ? " (learning)" : "", 100 * o.model_error, run.sim_seconds,
                o.can_link ? ", CAN link as the lock-step cluster's" : "");
    for (int k = 0; k < 4; ++k) {
      const auto& s = run.whole_run[static_cast<size_t>(k)];
      const auto& w = run.last_window[static_cast<size_t>(k)];
      std::printf("  %-10s MSE %.3g rad^2  nMSE %.4f  RMS tau_h %.2f N m  max |torque| %.1f N m"
                  "  (last 10 s: nMSE %.4f, RMS tau_h %.2f)\n",
                  control::hualex_joint_name(k), s.mse_rad2, s.nmse, s.rms_interaction_torque_nm,
                  s.max_abs_torque_nm, w.nmse, w.rms_interaction_torque_nm);
    }
    std::printf("  phase agreement left %.1f %%, right %.1f %%; %lu steps in %.2f s wall%s\n",
                100 * run.phase_agreement[0], 100 * run.phase_agreement[1],
                static_cast<unsigned long>(run.steps), wall, run.diverged ? "  DIVERGED" : "");
  }
  return run.diverged ? 1 : 0;
}

}  // namespace exo::sim
