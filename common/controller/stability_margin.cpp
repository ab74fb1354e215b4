#include "controller/stability_margin.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <stdexcept>
#include <string>

namespace exo::controller {

namespace {

constexpr int kGridPoints = 48;

std::array<double, kGridPoints> frequency_grid() {
  std::array<double, kGridPoints> w{};
  const double lo = std::log(0.5), hi = std::log(500.0);
  for (int i = 0; i < kGridPoints; ++i) {
    w[static_cast<size_t>(i)] = std::exp(lo + (hi - lo) * i / (kGridPoints - 1));
  }
  return w;
}

const std::array<double, kGridPoints> kGrid = frequency_grid();

}  // namespace

double small_gain_margin(const StabilityJointModel& m, const control::MultiControllerGains& g) {
  if (!(g.alpha >= 1.0) || !(m.inertia_kg_m2 > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  const double loop_gain = 1.0 - 1.0 / g.alpha;  // |G C| = |S (1 - 1/alpha) L^|
  const double k = m.pilot_stiffness_nm_per_rad + g.p;
  const double c = m.pilot_damping_nms_per_rad + g.d;
  double smallest = std::numeric_limits<double>::infinity();
  for (const double w : kGrid) {
    const std::complex<double> load(m.stiffness_nm_per_rad - m.inertia_kg_m2 * w * w,
                                    m.damping_nms_per_rad * w);
    const std::complex<double> impedance(k, c * w);
    smallest = std::min(smallest, std::abs(1.0 + impedance / load));
  }
  return smallest - loop_gain;
}

std::array<StabilityJointModel, 4> stability_models_for(const char* plant) {
  const std::string name = plant == nullptr ? "" : plant;
  if (name == "1dof") return {};
  if (name == "hualex") {
    const StabilityJointModel hip{2.4, 1.0, 0.0, 900.0, 20.0};
    const StabilityJointModel knee{0.5, 1.0, 0.0, 600.0, 10.0};
    return {hip, knee, hip, knee};
  }
  throw std::invalid_argument("stability models: unknown plant '" + name + "'");
}

}  // namespace exo::controller
