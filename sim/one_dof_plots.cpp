#include "one_dof_plots.hpp"

#include <cmath>
#include <utility>
#include <vector>

#include "plot/figure.hpp"

namespace exo::sim {

void write_one_dof_plot(const OneDofRunResult& run, const std::string& title,
                        const std::string& path, const OneDofRunResult* baseline) {
  plot::Series pilot{"pilot angle (true)", {}, {}, {}, 2.0, false};
  plot::Series predicted{"predicted pilot angle", {}, {}, {}, 1.0, true};
  plot::Series exo{"exo angle (true)", {}, {}, {}, 1.5, false};
  plot::Series interaction{"interaction torque tau_h", {}, {}, {}, 1.5, false};
  plot::Series actuator{"actuator torque tau_e + tau_c", {}, {}, {}, 1.0, false};
  for (auto* s : {&pilot, &predicted, &exo, &interaction, &actuator}) {
    s->x.reserve(run.trace.size());
    s->y.reserve(run.trace.size());
  }
  for (const auto& t : run.trace) {
    pilot.x.push_back(t.time_s);
    pilot.y.push_back(t.pilot_position);
    predicted.x.push_back(t.time_s);
    predicted.y.push_back(t.predicted_position);
    exo.x.push_back(t.time_s);
    exo.y.push_back(t.exo_position);
    interaction.x.push_back(t.time_s);
    interaction.y.push_back(t.interaction_torque);
    actuator.x.push_back(t.time_s);
    actuator.y.push_back(t.actuator_torque);
  }
  // RMS per pilot cycle: the rig's pilots move at about 1 Hz, so 1 s windows (as the monitor's
  // cycle_rms.png does for the 1-DOF rig); a window is drawn at its centre once complete.
  const auto per_cycle = [](const OneDofRunResult& r, const std::string& which, bool dashed) {
    constexpr double kCycleS = 1.0;
    std::pair<plot::Series, plot::Series> out{{"interaction torque" + which, {}, {}, {}, 2.0, dashed},
                                              {"tracking error pilot - exo" + which, {}, {}, {}, 2.0, dashed}};
    double sum_torque = 0.0, sum_error = 0.0, window_start = 0.0;
    std::size_t count = 0;
    for (const auto& t : r.trace) {
      if (count == 0) window_start = std::floor(t.time_s / kCycleS) * kCycleS;
      if (t.time_s >= window_start + kCycleS) {
        out.first.x.push_back(window_start + 0.5 * kCycleS);
        out.first.y.push_back(std::sqrt(sum_torque / static_cast<double>(count)));
        out.second.x.push_back(window_start + 0.5 * kCycleS);
        out.second.y.push_back(std::sqrt(sum_error / static_cast<double>(count)));
        sum_torque = sum_error = 0.0;
        count = 0;
        window_start = std::floor(t.time_s / kCycleS) * kCycleS;
      }
      sum_torque += t.interaction_torque * t.interaction_torque;
      const double e = t.pilot_position - t.exo_position;
      sum_error += e * e;
      ++count;
    }
    return out;
  };
  auto [rms_torque, rms_error] = per_cycle(run, baseline ? ", learned" : "", false);
  std::vector<plot::Series> torque_cycles{rms_torque}, error_cycles{rms_error};
  if (baseline) {
    auto [base_torque, base_error] = per_cycle(*baseline, ", default gains", true);
    torque_cycles.push_back(base_torque);
    error_cycles.push_back(base_error);
  }
  plot::Series alpha{"alpha (-)", {}, {}, {}, 1.5, false};
  plot::Series p{"P / 10 (N m/rad)", {}, {}, {}, 1.5, false};
  plot::Series d{"D (N m s/rad)", {}, {}, {}, 1.5, false};
  for (std::size_t k = 0; k < run.trace.size(); k += 10) {
    const auto& t = run.trace[k];
    alpha.x.push_back(t.time_s);
    alpha.y.push_back(t.alpha);
    p.x.push_back(t.time_s);
    p.y.push_back(0.1 * t.p);
    d.x.push_back(t.time_s);
    d.y.push_back(t.d);
  }
  plot::Figure figure;
  figure.title = title;
  figure.panel_height_px = 320;
  figure.panels.push_back({"Joint angle", "time (s)", "angle (rad)", {pilot, predicted, exo}, {}, {}, false});
  figure.panels.push_back({"Torques", "time (s)", "torque (N m)", {interaction, actuator}, {}, {}, false});
  figure.panels.push_back({"Interaction torque, RMS per 1 s pilot cycle", "time (s)", "RMS torque (N m)",
                           torque_cycles, {}, {}, false});
  figure.panels.push_back({"Tracking error, RMS per 1 s pilot cycle", "time (s)", "RMS error (rad)",
                           error_cycles, {}, {}, false});
  figure.panels.push_back({"Gains in force (alpha, P, D)", "time (s)", "gain (units in legend)",
                           {alpha, p, d}, {}, {}, false});
  plot::write_png(figure, path);
}

}  // namespace exo::sim
