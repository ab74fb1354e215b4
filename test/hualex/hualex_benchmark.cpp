// Cost of HUALEX's leg dynamics (reported by `deploy/exo bench`, never asserted): what the
// controller's phase-switched model evaluates per leg at 1 kHz (M, C, G and the inverse
// dynamics of the swing and stance chains) and what the simulated plant integrates per step.
#include <benchmark/benchmark.h>

#include <cmath>

#include "hualex/assets.hpp"
#include "hualex/leg_dynamics.hpp"

namespace exo::hualex {
namespace {

const ExoModel& exo_model() {
  static const HualexAssets assets = HualexAssets::load(find_deploy_dir());
  return assets.nominal_exo;
}

// q, q', q'' of a walking-like motion at sample k (1 kHz), N coordinates.
template <int N>
void motion_at(uint64_t k, Eigen::Matrix<double, N, 1>& q, Eigen::Matrix<double, N, 1>& qd,
               Eigen::Matrix<double, N, 1>& qdd) {
  const double t = 0.001 * static_cast<double>(k % 1000), w = 2 * 3.141592653589793;
  for (int i = 0; i < N; ++i) {
    q(i) = 0.3 * std::sin(w * t + i);
    qd(i) = 0.3 * w * std::cos(w * t + i);
    qdd(i) = -0.3 * w * w * std::sin(w * t + i);
  }
}

// Swing: the 2-link chain at the hip; inverse dynamics computes M, C, G, then M q'' + C q' + G.
void BM_SwingLegInverseDynamics(benchmark::State& state) {
  const SwingLegModel model = make_swing_leg_model(exo_model().leg(Side::kLeft));
  SwingLegWorkspace ws;
  Eigen::Vector2d q, qd, qdd;
  uint64_t k = 0;
  for (auto _ : state) {
    motion_at<2>(k++, q, qd, qdd);
    benchmark::DoNotOptimize(inverse_dynamics(model, ws, q, qd, qdd).data());
  }
}
BENCHMARK(BM_SwingLegInverseDynamics)->Unit(benchmark::kNanosecond);

// Stance: the 3-link chain from the ankle with the backpack.
void BM_StanceLegInverseDynamics(benchmark::State& state) {
  const StanceLegModel model = make_stance_leg_model(exo_model(), Side::kLeft);
  StanceLegWorkspace ws;
  Eigen::Vector3d q, qd, qdd;
  uint64_t k = 0;
  for (auto _ : state) {
    motion_at<3>(k++, q, qd, qdd);
    benchmark::DoNotOptimize(inverse_dynamics(model, ws, q, qd, qdd).data());
  }
}
BENCHMARK(BM_StanceLegInverseDynamics)->Unit(benchmark::kNanosecond);

// The plant: one RK4 step (four forward-dynamics evaluations, Cholesky of M each) of the stance
// chain, 1 ms.
void BM_StanceLegRk4Step(benchmark::State& state) {
  const StanceLegModel model = make_stance_leg_model(exo_model(), Side::kLeft);
  StanceLegWorkspace ws;
  Eigen::Vector3d q, qd, qdd;
  StanceLegState s;
  const Eigen::Vector3d tau(0.0, 5.0, -5.0);
  uint64_t k = 0;
  for (auto _ : state) {
    // Restart from the walking-like motion so the state never drifts far from the gait.
    motion_at<3>(k++, q, qd, qdd);
    s.position = q;
    s.velocity = qd;
    rk4_step(model, ws, s, tau, 0.001);
    benchmark::DoNotOptimize(s.position.data());
  }
}
BENCHMARK(BM_StanceLegRk4Step)->Unit(benchmark::kNanosecond);

}  // namespace
}  // namespace exo::hualex

BENCHMARK_MAIN();
