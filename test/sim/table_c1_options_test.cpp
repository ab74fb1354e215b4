// exo-sim experiment table-c1's options over whole runs: --seeds K (the means of the per-seed
// rows), --learners (each layout), --learner-set and the reward weights (the learners and their
// frozen-actor controls change, the fixed gains do not), and their bad values (exit 2, one line);
// the frozen-actor control is the learner without its updates (--updates-per-step 0). Not labelled
// threaded: the parallel runs these go through are test_exo_sim_progress's, which the TSan tree
// runs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "sim/exo_sim_process.hpp"

namespace {

using exo::sim_test::exo_sim;
using exo::sim_test::progress_lines;

// --seeds K: the table for the learner seeds 1, 11, ...; each pilot's row is the mean of its
// per_seed rows (nMSE with its sample sd), the goal counts the 18 right hip / right knee cells
// whose mean is below the fixed gains' mean, and the progress counts every seed's runs.
TEST(ExperimentProgress, TableC1OverSeveralSeedsReportsTheMeansOfItsPerSeedRows) {
  const auto r =
      exo_sim("experiment table-c1 --duration 11 --jobs 2 --json --seeds 2", "experiment_c1_seeds");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("seeds"), nlohmann::json::array({1, 11}));
  const auto lines = progress_lines(r.err, "table-c1");
  EXPECT_EQ(lines.back().rfind("table-c1: 54/54 runs (100 %)", 0), 0u) << lines.back();
  int better = 0, better_than_frozen = 0;
  int cells = 0;
  for (const char* pilot : {"A", "B", "C"}) {
    const auto& row = j.at("pilots").at(pilot);
    const auto& per_seed = row.at("per_seed");
    ASSERT_EQ(per_seed.size(), 2u) << pilot;
    const uint64_t offset = pilot[0] - 'A';
    EXPECT_EQ(per_seed[0].at("seed"), 1 + offset);
    EXPECT_EQ(per_seed[1].at("seed"), 11 + offset);
    for (const char* joint : {"right_hip", "right_knee", "left_hip", "left_knee"}) {
      const double a = per_seed[0].at("nmse").at(joint);
      const double b = per_seed[1].at("nmse").at(joint);
      EXPECT_NEAR(row.at("nmse").at(joint).get<double>(), (a + b) / 2.0, 1e-12)
          << pilot << " " << joint;
      EXPECT_NEAR(row.at("nmse_std").at(joint).get<double>(), std::abs(a - b) / std::sqrt(2.0),
                  1e-12);
      EXPECT_NE(a, b) << "the two seeds walked the same: " << pilot << " " << joint;
      // The frozen-actor control: its row is the mean of its per-seed rows too, and it is a run
      // of its own (the learner's updates change the walk).
      const double fa = per_seed[0].at("frozen_actor").at("nmse").at(joint);
      const double fb = per_seed[1].at("frozen_actor").at("nmse").at(joint);
      EXPECT_NEAR(row.at("frozen_actor").at("nmse").at(joint).get<double>(), (fa + fb) / 2.0,
                  1e-12);
      EXPECT_NE(fa, a) << "the frozen actor walked as the learner: " << pilot << " " << joint;
    }
    for (const char* env : {"flat", "slope", "stairs"}) {
      const auto& e = row.at("environments").at(env);
      for (const char* joint : {"right_hip", "right_knee"}) {
        const double learned = e.at("nmse").at(joint);
        const double fixed = e.at("fixed_gains").at("nmse").at(joint);
        EXPECT_NEAR(learned,
                    (per_seed[0].at("environments").at(env).at("nmse").at(joint).get<double>() +
                     per_seed[1].at("environments").at(env).at("nmse").at(joint).get<double>()) /
                        2.0,
                    1e-12);
        const double frozen = e.at("frozen_actor").at("nmse").at(joint);
        better += learned < fixed ? 1 : 0;
        better_than_frozen += learned < frozen ? 1 : 0;
        ++cells;
      }
    }
    // Convergence: the count of seeds that settled, and the mean over them (null if none).
    for (const char* time : {"actor_s", "critic_s", "actor_settling_s", "critic_settling_s"}) {
      int settled = 0;
      for (const auto& one : per_seed) settled += one.at(time).is_null() ? 0 : 1;
      EXPECT_EQ(row.at(std::string(time) + "_converged"), settled) << pilot << " " << time;
      EXPECT_EQ(row.at(time).is_null(), settled == 0) << pilot << " " << time;
    }
  }
  EXPECT_EQ(cells, 18);
  EXPECT_EQ(j.at("goal").at("cells"), 18);
  EXPECT_EQ(j.at("goal").at("cells_better"), better);
  EXPECT_EQ(j.at("goal").at("worse").size(), static_cast<size_t>(18 - better));
  EXPECT_EQ(j.at("goal").at("frozen_actor").at("cells"), 18);
  EXPECT_EQ(j.at("goal").at("frozen_actor").at("cells_better"), better_than_frozen);
  EXPECT_EQ(j.at("goal").at("frozen_actor").at("worse").size(),
            static_cast<size_t>(18 - better_than_frozen));
}

// The frozen-actor control is the learner with its updates taken away and nothing else: with
// --updates-per-step 0 the "learning" runs make no updates either, and then they are the frozen
// runs bit for bit (the same initial actor, the same exploration-noise draws, the same walks).
TEST(ExperimentProgress, TableC1FrozenActorIsTheLearnerWithoutUpdates) {
  const auto r = exo_sim("experiment table-c1 --duration 11 --jobs 2 --json --updates-per-step 0",
                         "experiment_c1_no_updates");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* pilot : {"A", "B", "C"}) {
    const auto& row = j.at("pilots").at(pilot);
    EXPECT_EQ(row.at("nmse"), row.at("frozen_actor").at("nmse")) << pilot;
    EXPECT_EQ(row.at("rms_interaction_torque_nm"),
              row.at("frozen_actor").at("rms_interaction_torque_nm"))
        << pilot;
    for (const char* env : {"flat", "slope", "stairs"}) {
      const auto& e = row.at("environments").at(env);
      EXPECT_EQ(e.at("nmse"), e.at("frozen_actor").at("nmse")) << pilot << " " << env;
      EXPECT_FALSE(e.at("frozen_actor").at("diverged").get<bool>()) << pilot << " " << env;
      // ... and not the fixed gains: the untrained actor chooses its own gains.
      EXPECT_NE(e.at("nmse"), e.at("fixed_gains").at("nmse")) << pilot << " " << env;
    }
  }
  EXPECT_EQ(j.at("goal").at("frozen_actor").at("cells_better"), 0);
}

// The learner layouts of Table C1 (--learners; joint-identity when none is given, as HUALEX's
// learner everywhere): the JSON says which ran; an unknown one is a command-line error (exit 2)
// naming the choices.
//
// --learner-set and the reward weights (here with the default layout's run as the reference, to
// keep the test short under the sanitizers) change the preset and the reward for every learner and
// say so in the JSON; the fixed-gain references do not depend on them (bit for bit), the learned
// results do; a bad setting or weight is one line and exit 2 before anything runs.
TEST(ExperimentProgress, TableC1RunsEachLearnerLayoutAndPresetChangeAndRejectsBadOnes) {
  nlohmann::json preset;
  for (const std::string layout : {"", "shared", "per-kind"}) {
    const auto r = exo_sim("experiment table-c1 --duration 11 --jobs 2 --json" +
                               (layout.empty() ? std::string() : " --learners " + layout),
                           "experiment_c1_" + (layout.empty() ? std::string("default") : layout));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    if (layout.empty()) preset = j;
    EXPECT_EQ(j.at("learner_settings"), nlohmann::json::object());
    EXPECT_EQ(j.at("learners"), layout.empty() ? "joint-identity" : layout);
    EXPECT_EQ(j.at("seeds"), nlohmann::json::array({1}));
    for (const char* pilot : {"A", "B", "C"}) {
      const auto& row = j.at("pilots").at(pilot);
      // One seed: the row is that seed's, and per_seed holds it once.
      ASSERT_EQ(row.at("per_seed").size(), 1u);
      EXPECT_EQ(row.at("per_seed")[0].at("nmse"), row.at("nmse"));
      EXPECT_FALSE(row.at("environments").at("flat").at("diverged").get<bool>())
          << layout << " " << pilot;
      EXPECT_GT(row.at("nmse").at("right_knee").get<double>(), 0.0) << layout << " " << pilot;
    }
  }
  const auto bad = exo_sim("experiment table-c1 --learners per-joint", "experiment_c1_bad");
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_NE(bad.err.find("per-joint"), std::string::npos) << bad.err;
  EXPECT_TRUE(bad.out.empty()) << bad.out;

  const auto changed = exo_sim(
      "experiment table-c1 --duration 11 --jobs 2 --json --learner-set p_max=200 --learner-set "
      "reward_scale=1 --reward-k2 1",
      "experiment_c1_learner_set");
  ASSERT_EQ(changed.exit_code, 0) << changed.err;
  const auto b = nlohmann::json::parse(changed.out);
  EXPECT_EQ(b.at("learner_settings"),
            nlohmann::json::parse(R"({"p_max": 200.0, "reward_scale": 1.0})"));
  EXPECT_EQ(b.at("reward_weights"), nlohmann::json::parse(R"({"k1": 1.0, "k2": 1.0})"));
  EXPECT_EQ(preset.at("reward_weights"), nlohmann::json::parse(R"({"k1": 1.0, "k2": 2.0})"));
  int differ = 0, differ_frozen = 0;
  for (const char* pilot : {"A", "B", "C"}) {
    for (const char* env : {"flat", "slope", "stairs"}) {
      const auto& ea = preset.at("pilots").at(pilot).at("environments").at(env);
      const auto& eb = b.at("pilots").at(pilot).at("environments").at(env);
      EXPECT_EQ(ea.at("fixed_gains"), eb.at("fixed_gains")) << pilot << " " << env;
      differ += ea.at("nmse") != eb.at("nmse");
      // The control runs the changed preset too (here P's bound moves the untrained actor's P).
      differ_frozen += ea.at("frozen_actor").at("nmse") != eb.at("frozen_actor").at("nmse");
    }
  }
  EXPECT_EQ(differ, 9) << "a learner with another preset learned the same";
  EXPECT_EQ(differ_frozen, 9) << "the frozen control did not take the preset's changes";
  for (const std::string setting : {"p_maximum=5", "reward_scale=0", "p_max=abc"}) {
    const auto r =
        exo_sim("experiment table-c1 --learner-set " + setting, "experiment_c1_bad_setting");
    EXPECT_EQ(r.exit_code, 2) << setting << ": " << r.err;
    EXPECT_NE(r.err.find("--learner-set: learner setting '" + setting + "'"), std::string::npos)
        << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
  for (const std::string weights : {"--reward-k1 0 --reward-k2 0", "--reward-k2 -1"}) {
    const auto r = exo_sim("experiment table-c1 " + weights, "experiment_c1_bad_weights");
    EXPECT_EQ(r.exit_code, 2) << weights << ": " << r.err;
    EXPECT_NE(r.err.find("--reward-k"), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
}

}  // namespace
