#include "monitor_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <system_error>

namespace exo::monitor {
namespace {

using nlohmann::json;

// JSON has no NaN: unknown values are null.
json number(double value) { return std::isfinite(value) ? json(value) : json(nullptr); }

template <class Value>
json per_joint(const MonitorCore& core, Value value) {
  json out = json::object();
  for (std::size_t j = 0; j < core.joints().size(); ++j) out[core.joints()[j]] = number(value(j));
  return out;
}

plot::Series series(const std::string& label, const DecimatedSeries& data, bool dashed = false) {
  plot::Series s;
  s.label = label;
  s.x = data.x();
  s.y = data.y();
  s.dashed = dashed;
  return s;
}

// A status-series column as a plot series over the monitor's time.
plot::Series status_series(const MonitorCore& core, const std::string& label,
                           double StatusPoint::*field) {
  plot::Series s;
  s.label = label;
  for (const auto& p : core.status_series()) {
    s.x.push_back(p.time_s);
    s.y.push_back(p.*field);
  }
  return s;
}

std::string fixed(double value, int digits) {
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", digits, value);
  return text;
}

// Means of a series over consecutive windows of width_s (x: the window's centre): the gains move
// every 10 ms while the policy explores, and a 100 Hz trace of them is a solid band.
plot::Series window_means(const std::string& label, const DecimatedSeries& data, double width_s) {
  plot::Series out;
  out.label = label;
  double sum = 0.0, start = 0.0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < data.x().size(); ++i) {
    const double window = std::floor(data.x()[i] / width_s) * width_s;
    if (count > 0 && window != start) {
      out.x.push_back(start + 0.5 * width_s);
      out.y.push_back(sum / static_cast<double>(count));
      sum = 0.0;
      count = 0;
    }
    start = window;
    if (std::isfinite(data.y()[i])) {
      sum += data.y()[i];
      ++count;
    }
  }
  if (count > 0) {
    out.x.push_back(start + 0.5 * width_s);
    out.y.push_back(sum / static_cast<double>(count));
  }
  return out;
}

// The gait phases as a band: per leg two lanes (left around 1, right around 0), stance (dark)
// above swing (light), a thick line where the leg is in that phase, a gap elsewhere.
plot::Panel gait_band_panel(const MonitorCore& core, double from_s) {
  plot::Panel band{"gait phase (GaitPhase): upper lane stance, lower lane swing", "time (s)",
                   "leg (1 left, 0 right)"};
  band.y_range = std::pair{-0.6, 1.6};
  const std::array<std::uint8_t, 3> stance_rgb{40, 60, 120}, swing_rgb{150, 190, 235};
  const auto leg = [&](const DecimatedSeries& phases, double level, const std::string& name) {
    plot::Series stance, swing;
    stance.label = name + " stance";
    swing.label = name + " swing";
    stance.rgb = stance_rgb;
    swing.rgb = swing_rgb;
    stance.line_width = swing.line_width = 9.0;
    for (std::size_t i = 0; i < phases.x().size(); ++i) {
      if (phases.x()[i] < from_s) continue;
      const auto phase = static_cast<LegPhase>(static_cast<int>(phases.y()[i]));
      stance.x.push_back(phases.x()[i]);
      swing.x.push_back(phases.x()[i]);
      stance.y.push_back(phase == LegPhase::kStance ? level + 0.18 : std::nan(""));
      swing.y.push_back(phase == LegPhase::kSwing ? level - 0.18 : std::nan(""));
    }
    band.series.push_back(std::move(stance));
    band.series.push_back(std::move(swing));
  };
  leg(core.left_phase_series(), 1.0, "left");
  leg(core.right_phase_series(), 0.0, "right");
  return band;
}

}  // namespace

// The input checks both sensor_frame readers report (their summary.json objects add their own).
json sensor_frame_checks_json(const SensorFrameChecksSample& c) {
  return {{"frames_received", c.frames_received},
          {"frames_accepted", c.frames_accepted},
          {"frames_rejected", c.frames_rejected},
          {"rejected",
           {{"joint_count", c.joint_count_mismatches},
            {"node_status", c.node_status_invalid},
            {"future_stamp", c.future_stamps}}},
          {"repeated_frames", c.repeated_frames},
          {"restarts", c.restarts},
          {"sensor_frames_lost", c.sensor_frames_lost},
          {"last_rejection", c.last_rejection},
          {"last_rejection_sample_index", c.last_rejection_sample_index}};
}

json summary_json(const MonitorCore& core, double duration_s) {
  json s = json::object();
  s["duration_s"] = number(duration_s);
  s["joints"] = core.joints();
  const auto& ctrl = core.last_controller_status();
  s["controller_rate_hz"] = number(core.controller_rate_hz());
  s["loop_period_mean_us"] = ctrl ? number(ctrl->loop_period_mean_us) : json(nullptr);
  s["loop_jitter_us"] = ctrl ? number(ctrl->loop_jitter_us) : json(nullptr);
  s["deadline_misses"] = ctrl ? json(ctrl->deadline_misses) : json(nullptr);
  s["deadline_miss_percent"] = number(core.deadline_miss_percent());
  const auto version = core.policy_version_last();
  s["policy_version_last"] = version ? json(*version) : json(nullptr);
  s["policy_source_last"] =
      ctrl ? json(ctrl->learned_policy ? "learned" : "default_gains") : json(nullptr);
  s["default_gains_reason"] = ctrl && !ctrl->learned_policy ? json(ctrl->reason) : json(nullptr);
  const auto first_learned = core.first_learned_policy_time_s();
  s["first_learned_policy_s"] = first_learned ? number(*first_learned) : json(nullptr);
  s["policy_snapshots_received"] = core.snapshots();
  const auto snapshot = core.last_snapshot_version();
  s["policy_snapshot_version_last"] = snapshot ? json(*snapshot) : json(nullptr);

  s["nmse"] = per_joint(core, [&](std::size_t j) { return core.tracking(j).nmse; });
  s["nmse_first_half"] = per_joint(core, [&](std::size_t j) { return core.first_half(j).nmse(); });
  s["nmse_second_half"] =
      per_joint(core, [&](std::size_t j) { return core.second_half(j).nmse(); });
  s["mse_rad2"] = per_joint(core, [&](std::size_t j) {
    return core.tracking(j).samples ? core.tracking(j).mse_rad2 : std::nan("");
  });
  s["rms_interaction_torque_nm"] = per_joint(core, [&](std::size_t j) {
    return core.tracking(j).samples ? core.tracking(j).rms_interaction_torque_nm : std::nan("");
  });
  s["rms_interaction_torque_nm_first_half"] =
      per_joint(core, [&](std::size_t j) { return core.first_half(j).rms_interaction(); });
  s["rms_interaction_torque_nm_second_half"] =
      per_joint(core, [&](std::size_t j) { return core.second_half(j).rms_interaction(); });
  s["max_abs_command_torque_nm"] = per_joint(core, [&](std::size_t j) {
    return core.commands() ? core.max_abs_command_torque_nm(j) : std::nan("");
  });

  s["bus_load_percent"] = number(core.mean_bus_load_percent());
  s["bus_load_percent_max"] = number(core.max_bus_load_percent());
  const auto& gateway = core.last_gateway_status();
  s["can_frames_rejected"] = gateway ? json(gateway->frames_rejected) : json(nullptr);
  s["e2e_latency_us"] = gateway ? json{{"median", number(core.e2e_latency_quantile_us(0.5))},
                                       {"p99", number(core.e2e_latency_quantile_us(0.99))},
                                       {"p999", number(core.e2e_latency_quantile_us(0.999))},
                                       {"max", metrics::latency_samples(gateway->latency_histogram) > 0
                                                   ? number(gateway->latency_max_us)
                                                   : json(nullptr)},
                                       {"samples", metrics::latency_samples(gateway->latency_histogram)}}
                                : json(nullptr);
  s["cycles_without_command_percent"] = number(core.cycles_without_command_percent());
  s["gateway_commands"] = gateway ? json{{"on_time", gateway->commands_on_time},
                                         {"late", gateway->commands_late},
                                         {"duplicated", gateway->commands_duplicated},
                                         {"stale", gateway->commands_stale},
                                         {"foreign", gateway->commands_foreign},
                                         {"foreign_writers", gateway->foreign_writers},
                                         {"cycles", gateway->cycles_published},
                                         {"cycles_without_command", gateway->cycles_without_command},
                                         {"cycles_since_first_command",
                                          gateway->cycles_since_first_command}}
                                  : json(nullptr);
  s["security"] = {{"dds_security", core.security().enabled},
                   {"participants_authenticated", core.security().participants_authenticated},
                   {"participants_unauthenticated", core.security().participants_unauthenticated},
                   {"participants_rejected", core.security().participants_rejected}};
  // Samples of writers other than the bound one, rejected (dds/writer_binding.hpp).
  s["foreign_writers"] = {
      {"joint_command", gateway ? json{{"rejected", gateway->commands_foreign},
                                       {"writers", gateway->foreign_writers}}
                                : json(nullptr)},
      {"policy_snapshot", ctrl ? json{{"rejected", ctrl->policy_snapshots_foreign},
                                      {"writers", ctrl->policy_foreign_writers}}
                               : json(nullptr)}};
  const auto realtime = [](bool rt, std::int32_t priority, bool counting, std::uint64_t allocations) {
    return json{{"sched_fifo", rt},
                {"priority", priority},
                {"rt_thread_allocations", counting ? json(allocations) : json(nullptr)}};
  };
  s["realtime"] = {
      {"controller", ctrl ? realtime(ctrl->realtime, ctrl->rt_priority, ctrl->allocation_counting,
                                     ctrl->rt_thread_allocations)
                          : json(nullptr)},
      {"gateway", gateway ? realtime(gateway->realtime, gateway->rt_priority,
                                     gateway->allocation_counting, gateway->rt_thread_allocations)
                          : json(nullptr)}};

  json received = json::object(), lost = json::object(), reordered = json::object(),
       dropped = json::object();
  for (const auto& [topic, c] : core.topic_counters()) {
    received[topic] = c.received;
    lost[topic] = c.lost;
    reordered[topic] = c.reordered;
    dropped[topic] = c.monitor_dropped;
  }
  s["messages_received"] = received;
  s["messages_lost"] = lost;
  s["messages_reordered"] = reordered;
  s["monitor_dropped"] = dropped;
  s["sim_truth_samples"] = core.truth_samples();
  s["sim_truth_repeated"] = core.truth_repeated();
  s["joint_commands"] = core.commands();
  // The input checks of the sensor_frame readers (EstimatorStatus, GaitStatus), as last reported.
  if (const auto& e = core.last_estimator_status()) {
    json j = sensor_frame_checks_json(*e);
    j["rejected"]["imu"] = e->imu_rejected;
    j["rejected"]["encoder_reading"] = e->encoder_readings_rejected;
    j["skipped_samples"] = e->skipped_samples;
    s["estimator"] = std::move(j);
  } else {
    s["estimator"] = nullptr;
  }
  if (const auto& g = core.last_gait_status()) {
    json j = sensor_frame_checks_json(*g);
    j["rejected"]["plantar_pressure"] = g->plantar_pressure_invalid;
    j["strides"] = {{"left", g->left_strides}, {"right", g->right_strides}};
    s["gait"] = std::move(j);
  } else {
    s["gait"] = nullptr;
  }
  if (const auto& learner = core.last_learner_status()) {
    s["learner"] = {{"updates", learner->updates},
                    {"transitions_received", learner->transitions_received},
                    {"transitions_rejected", learner->transitions_rejected},
                    {"policy_version", learner->policy_version},
                    {"actor_loss", number(learner->actor_loss)},
                    {"critic_loss", number(learner->critic_loss)}};
  } else {
    s["learner"] = nullptr;
  }
  return s;
}

plot::Figure tracking_figure(const MonitorCore& core) {
  plot::Figure figure;
  figure.title = "Tracking: pilot vs exoskeleton (simulator truth)";
  figure.panel_height_px = 260;
  for (std::size_t j = 0; j < core.joints().size(); ++j) {
    plot::Panel panel;
    panel.title = core.joints()[j];
    panel.x_label = "time (s)";
    panel.y_label = "angle (rad)";
    panel.series = {series("pilot", core.pilot_series(j)),
                    series("exo", core.exo_series(j), true)};
    figure.panels.push_back(std::move(panel));
  }
  return figure;
}

plot::Figure interaction_torque_figure(const MonitorCore& core) {
  plot::Figure figure;
  figure.title = "Interaction torque (simulator truth)";
  plot::Panel panel;
  panel.x_label = "time (s)";
  panel.y_label = "torque (N m)";
  for (std::size_t j = 0; j < core.joints().size(); ++j) {
    panel.series.push_back(series(core.joints()[j], core.interaction_series(j)));
  }
  figure.panels.push_back(std::move(panel));
  return figure;
}

plot::Figure learner_figure(const MonitorCore& core) {
  plot::Figure figure;
  figure.title = "Learner";
  plot::Panel losses;
  losses.title = "losses (LearnerStatus)";
  losses.x_label = "monitor time (s)";
  losses.y_label = "loss";
  losses.series = {status_series(core, "actor", &StatusPoint::actor_loss),
                   status_series(core, "critic", &StatusPoint::critic_loss)};
  plot::Panel versions;
  versions.title = "policy version";
  versions.x_label = "monitor time (s)";
  versions.y_label = "version";
  versions.series = {
      status_series(core, "in force (ControllerStatus)", &StatusPoint::controller_policy_version),
      status_series(core, "published (PolicySnapshot)", &StatusPoint::snapshot_policy_version)};
  versions.series[1].dashed = true;
  figure.panels = {std::move(losses), std::move(versions)};
  return figure;
}

plot::Figure latency_figure(const MonitorCore& core) {
  plot::Figure figure;
  figure.title = "End-to-end latency: a cycle's last feedback frame in -> its command frame out";
  figure.panel_height_px = 320;
  plot::Panel histogram;
  histogram.title = "latency histogram, whole run (GatewayStatus, 10 us bins)";
  histogram.x_label = "latency (us)";
  histogram.y_label = "commands";
  histogram.log_y = true;
  plot::Series bars;
  bars.label = "commands per bin";
  double highest_us = 0.0;
  if (const auto& gateway = core.last_gateway_status()) {
    const double width_us = static_cast<double>(metrics::kLatencyBinWidth_ns) * 1e-3;
    for (std::size_t bin = 0; bin < metrics::kLatencyBins; ++bin) {
      const double count = gateway->latency_histogram[bin];
      if (count <= 0.0) continue;
      // A step outline: the bin's top edge, dropping to the axis on both sides.
      const double left = static_cast<double>(bin) * width_us;
      for (const auto& [x, y] : {std::pair{left, 0.5}, {left, count}, {left + width_us, count},
                                 {left + width_us, 0.5}}) {
        bars.x.push_back(x);
        bars.y.push_back(y);
      }
      highest_us = left + width_us;
    }
    for (const auto& [q, name] : {std::pair{0.5, "median"}, {0.99, "p99"}, {0.999, "p99.9"}}) {
      const double value = core.e2e_latency_quantile_us(q);
      if (std::isfinite(value)) {
        char label[48];
        std::snprintf(label, sizeof label, "%s %.0f us", name, value);
        histogram.vertical_markers.push_back({std::min(value, highest_us), label});
      }
    }
  }
  histogram.series = {std::move(bars)};
  if (highest_us > 0.0) histogram.x_range = std::pair{0.0, highest_us};
  plot::Panel over_time;
  over_time.title = "latency per status interval";
  over_time.x_label = "monitor time (s)";
  over_time.y_label = "us";
  over_time.series = {status_series(core, "median", &StatusPoint::e2e_latency_median_us),
                      status_series(core, "p99", &StatusPoint::e2e_latency_p99_us)};
  plot::Panel missing;
  missing.title = "cycles without a command before the next cycle (per status interval)";
  missing.x_label = "monitor time (s)";
  missing.y_label = "% of cycles";
  missing.series = {
      status_series(core, "without command", &StatusPoint::cycles_without_command_percent)};
  plot::Panel misses;
  misses.title = "controller deadline misses between consecutive ControllerStatus";
  misses.x_label = "monitor time (s)";
  misses.y_label = "misses per second";
  misses.series = {series("deadline misses", core.deadline_miss_rate_series())};
  figure.panels = {std::move(histogram), std::move(over_time), std::move(missing), std::move(misses)};
  return figure;
}

plot::Figure cycle_rms_figure(const MonitorCore& core) {
  const std::vector<CycleRms> cycles = core.cycle_rms();
  const std::string cycle = core.cycles_from_gait()
                                ? "per gait cycle (left heel strike to the next)"
                                : "per " + fixed(core.config().fallback_cycle_samples *
                                                 core.config().sample_period_s, 1) +
                                      " s window (no gait phases)";
  plot::Figure figure;
  figure.title = "RMS " + cycle;
  figure.panel_height_px = 340;
  plot::Panel torque;
  torque.title = "interaction torque, RMS " + cycle;
  torque.x_label = "time (s)";
  torque.y_label = "RMS torque (N m)";
  plot::Panel error;
  error.title = "tracking error pilot - exo, RMS " + cycle;
  error.x_label = "time (s)";
  error.y_label = "RMS error (rad)";
  for (std::size_t j = 0; j < core.joints().size(); ++j) {
    plot::Series t, e;
    t.label = e.label = core.joints()[j];
    for (const auto& c : cycles) {
      const double middle = 0.5 * (c.start_s + c.end_s);
      t.x.push_back(middle);
      t.y.push_back(c.interaction_torque_nm[j]);
      e.x.push_back(middle);
      e.y.push_back(c.tracking_error_rad[j]);
    }
    torque.series.push_back(std::move(t));
    error.series.push_back(std::move(e));
  }
  figure.panels = {std::move(torque), std::move(error)};
  return figure;
}

plot::Figure gains_figure(const MonitorCore& core) {
  plot::Figure figure;
  figure.title = "Multi-controller gains in force (JointCommand), mean per 1 s";
  figure.panel_height_px = 280;
  plot::Panel alpha{"alpha: sensitivity amplification (1 = SAC off)", "time (s)", "alpha (-)"};
  plot::Panel p{"P: auxiliary PD stiffness", "time (s)", "P (N m/rad)"};
  plot::Panel d{"D: auxiliary PD damping", "time (s)", "D (N m s/rad)"};
  for (std::size_t j = 0; j < core.joints().size(); ++j) {
    alpha.series.push_back(window_means(core.joints()[j], core.alpha_series(j), 1.0));
    p.series.push_back(window_means(core.joints()[j], core.p_series(j), 1.0));
    d.series.push_back(window_means(core.joints()[j], core.d_series(j), 1.0));
  }
  figure.panels = {std::move(alpha), std::move(p), std::move(d)};
  return figure;
}

std::vector<plot::Figure> tracking_zoom_figures(const MonitorCore& core) {
  // The zoom: the last kZoomCycles completed cycles (and the running one), else the last 3 s.
  double zoom_from = -std::numeric_limits<double>::infinity();
  const auto& pilot0 = core.pilot_series(0);
  if (!pilot0.x().empty()) zoom_from = pilot0.x().back() - 3.0;
  const std::vector<CycleRms> cycles = core.cycle_rms();
  if (cycles.size() >= kZoomCycles) zoom_from = cycles[cycles.size() - kZoomCycles].start_s;
  const auto cut = [](const plot::Series& s, double from) {
    plot::Series out = s;
    out.x.clear();
    out.y.clear();
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (s.x[i] >= from) {
        out.x.push_back(s.x[i]);
        out.y.push_back(s.y[i]);
      }
    }
    return out;
  };
  std::vector<plot::Figure> columns;
  for (const bool zoom : {false, true}) {
    const double from = zoom ? zoom_from : -std::numeric_limits<double>::infinity();
    plot::Figure figure;
    figure.width_px = zoom ? 700 : 1000;
    figure.panel_height_px = 230;
    figure.title = zoom ? (cycles.size() >= kZoomCycles
                               ? "Zoom: the last " + std::to_string(kZoomCycles) + " cycles"
                               : std::string("Zoom: the last 3 s"))
                        : std::string("Whole run (simulator truth)");
    for (std::size_t j = 0; j < core.joints().size(); ++j) {
      plot::Panel panel{core.joints()[j] + " angle", "time (s)", "angle (rad)"};
      panel.series = {cut(series("pilot", core.pilot_series(j)), from),
                      cut(series("exo", core.exo_series(j), true), from)};
      figure.panels.push_back(std::move(panel));
    }
    plot::Panel torque{"interaction torque", "time (s)", "torque (N m)"};
    for (std::size_t j = 0; j < core.joints().size(); ++j) {
      torque.series.push_back(cut(series(core.joints()[j], core.interaction_series(j)), from));
    }
    figure.panels.push_back(std::move(torque));
    if (core.gait_phases() > 0) figure.panels.push_back(gait_band_panel(core, from));
    columns.push_back(std::move(figure));
  }
  return columns;
}

plot::Figure timing_figure(const MonitorCore& core) {
  plot::Figure figure;
  figure.title = "Controller loop timing and CAN bus load";
  figure.panel_height_px = 300;
  plot::Panel period;
  period.title = "loop period (mean per status)";
  period.x_label = "monitor time (s)";
  period.y_label = "us";
  period.series = {status_series(core, "period", &StatusPoint::loop_period_mean_us)};
  plot::Panel jitter;
  jitter.title = "loop jitter (std. dev. of the period)";
  jitter.x_label = "monitor time (s)";
  jitter.y_label = "us";
  jitter.series = {status_series(core, "jitter", &StatusPoint::loop_jitter_us)};
  plot::Panel misses;
  misses.title = "deadline misses (cumulative %)";
  misses.x_label = "monitor time (s)";
  misses.y_label = "%";
  misses.series = {status_series(core, "misses", &StatusPoint::deadline_miss_percent)};
  plot::Panel bus;
  bus.title = "CAN bus load (GatewayStatus)";
  bus.x_label = "monitor time (s)";
  bus.y_label = "%";
  bus.series = {status_series(core, "bus load", &StatusPoint::bus_load_percent)};
  figure.panels = {std::move(period), std::move(jitter), std::move(misses), std::move(bus)};
  return figure;
}

MonitorRecorder::MonitorRecorder(const std::string& directory, const MonitorCore& core)
    : directory_(directory), joints_(core.joints().size()) {
  std::error_code ec;
  std::filesystem::create_directories(directory_, ec);
  if (ec) throw std::runtime_error("cannot create output directory " + directory_ + ": " + ec.message());
  std::vector<std::string> tracking_columns = {"time_s", "sample_index"};
  for (const auto& joint : core.joints()) {
    tracking_columns.push_back(joint + "_pilot_rad");
    tracking_columns.push_back(joint + "_exo_rad");
    tracking_columns.push_back(joint + "_interaction_torque_nm");
  }
  tracking_ = std::make_unique<io::CsvWriter>(directory_ + "/tracking.csv", tracking_columns);
  std::vector<std::string> status_columns = {
      "time_s", "controller_rate_hz", "loop_period_mean_us", "loop_jitter_us",
      "deadline_miss_percent", "controller_policy_version", "snapshot_policy_version",
      "actor_loss", "critic_loss", "learner_updates", "bus_load_percent", "can_frames_rejected",
      "messages_lost", "e2e_latency_median_us", "e2e_latency_p99_us",
      "cycles_without_command_percent"};
  for (const auto& joint : core.joints()) status_columns.push_back("nmse_" + joint);
  status_ = std::make_unique<io::CsvWriter>(directory_ + "/status.csv", status_columns);
}

void MonitorRecorder::write_tracking_row(const MonitorCore& core) {
  const SimTruthSample& s = core.last_truth();
  std::vector<double> row = {static_cast<double>(s.sample_index) * core.config().sample_period_s,
                             static_cast<double>(s.sample_index)};
  for (std::size_t j = 0; j < joints_; ++j) {
    row.push_back(s.pilot_position_rad[j]);
    row.push_back(s.exo_position_rad[j]);
    row.push_back(s.interaction_torque_nm[j]);
  }
  tracking_->row(row);
}

void MonitorRecorder::write_status_row(const MonitorCore&, const StatusPoint& p) {
  std::vector<double> row = {p.time_s,           p.controller_rate_hz,     p.loop_period_mean_us,
                             p.loop_jitter_us,   p.deadline_miss_percent,  p.controller_policy_version,
                             p.snapshot_policy_version, p.actor_loss,      p.critic_loss,
                             p.learner_updates,  p.bus_load_percent,       p.frames_rejected,
                             p.messages_lost,    p.e2e_latency_median_us,  p.e2e_latency_p99_us,
                             p.cycles_without_command_percent};
  for (std::size_t j = 0; j < joints_; ++j) row.push_back(p.nmse[j]);
  status_->row(row);
}

void MonitorRecorder::write_plots(const MonitorCore& core) {
  plot::write_png(tracking_figure(core), directory_ + "/tracking.png");
  plot::write_png(interaction_torque_figure(core), directory_ + "/interaction_torque.png");
  plot::write_png(learner_figure(core), directory_ + "/learner.png");
  plot::write_png(timing_figure(core), directory_ + "/timing.png");
  plot::write_png(latency_figure(core), directory_ + "/latency.png");
  plot::write_png(cycle_rms_figure(core), directory_ + "/cycle_rms.png");
  plot::write_png(gains_figure(core), directory_ + "/gains.png");
  plot::write_png_side_by_side(tracking_zoom_figures(core), directory_ + "/tracking_zoom.png");
}

void MonitorRecorder::write_summary(const MonitorCore& core, double duration_s) {
  const std::string path = directory_ + "/summary.json";
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary);
    out << summary_json(core, duration_s).dump(2) << '\n';
    if (!out) throw std::runtime_error("cannot write " + temporary);
  }
  std::error_code ec;
  std::filesystem::rename(temporary, path, ec);
  if (ec) throw std::runtime_error("cannot write " + path + ": " + ec.message());
}

void MonitorRecorder::flush() {
  tracking_->flush();
  status_->flush();
}

}  // namespace exo::monitor
