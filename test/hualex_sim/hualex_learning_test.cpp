// HUALEX learning against its own control: pilot B on flat ground, 60 s, 10 % model error, the
// `exo-sim run --plant hualex --learn` defaults, against the same run with no updates (the frozen
// initial actor: the same initialisation, the same exploration noise). With the hydraulic
// actuators' limits in the law and the transitions recording the action of the torque actually
// applied (controller/controller_core.hpp, TransitionAction::kApplied), learning must beat its
// frozen actor on every seed, in RMS interaction torque and in nMSE (both over the whole run, the
// four joints).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <iostream>
#include <string>
#include <thread>

#include "hualex_simulation.hpp"

namespace exo::sim {
namespace {

struct LearningScore {
  double rms_interaction_nm = 0.0;  // sqrt of the mean over the joints of their mean square
  double mean_nmse = 0.0;
  bool diverged = true;
};

LearningScore run(const HualexAssets& assets, uint64_t seed, bool learn) {
  HualexScenario sc;  // pilot B, flat, multi-controller, 10 % model error
  for (int j = 0; j < 4; ++j) sc.gains[static_cast<size_t>(j)] = hualex_default_gains(sc.controller, j);
  sc.plant.pilot_motion.seed = seed;
  sc.plant.sensor_seed = seed;
  sc.duration_s = 60.0;
  if (!learn) sc.updates_per_rl_step = 0;
  learning::DdpgAgent agent(hualex_ddpg_config(seed));
  const HualexRunResult r = run_hualex(assets, sc, &agent);
  LearningScore s;
  double squares = 0.0;
  for (const auto& joint : r.whole_run) {
    squares += joint.rms_interaction_torque_nm * joint.rms_interaction_torque_nm;
    s.mean_nmse += joint.nmse / 4.0;
  }
  s.rms_interaction_nm = std::sqrt(squares / 4.0);
  s.diverged = r.diverged;
  return s;
}

TEST(HualexLearning, BeatsItsFrozenActorOnEverySeed) {
  const HualexAssets assets = HualexAssets::load(std::string(EXO_SOURCE_DIR) + "/deploy");
  std::array<LearningScore, 3> learned{}, frozen{};
  std::array<std::thread, 6> runs;
  for (size_t s = 0; s < 3; ++s) {
    runs[2 * s] = std::thread([&, s] { learned[s] = run(assets, s + 1, true); });
    runs[2 * s + 1] = std::thread([&, s] { frozen[s] = run(assets, s + 1, false); });
  }
  for (auto& t : runs) t.join();
  for (size_t s = 0; s < 3; ++s) {
    std::cout << "seed " << s + 1 << ": RMS interaction torque learned " << learned[s].rms_interaction_nm
              << " frozen " << frozen[s].rms_interaction_nm << " N m; nMSE learned "
              << learned[s].mean_nmse << " frozen " << frozen[s].mean_nmse << "\n";
    ASSERT_FALSE(learned[s].diverged || frozen[s].diverged) << "seed " << s + 1;
    EXPECT_LT(learned[s].rms_interaction_nm, frozen[s].rms_interaction_nm) << "seed " << s + 1;
    EXPECT_LT(learned[s].mean_nmse, frozen[s].mean_nmse) << "seed " << s + 1;
  }
}

}  // namespace
}  // namespace exo::sim
