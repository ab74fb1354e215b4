// The adaptation experiment (sim/adaptation_experiment.hpp) on short walks: the JSON has the
// documented shape, and the invariants of its design hold -- the frozen branch continues the very
// learner of the pre-change walk (copying it equals re-running it), it equals the online branch
// when no updates run, and the oracle's tuned gains are not worse than the before-tuned ones on
// its own tuning walk.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "hualex/pilot_scaling.hpp"

#include "adaptation_experiment.hpp"

namespace exo::sim {
namespace {

AdaptationOptions short_options() {
  AdaptationOptions o;
  o.seeds = 2;
  o.before_s = 4.0;
  o.after_s = 3.0;
  o.tuning_walk_s = 3.0;
  o.tuning_score_s = 2.0;
  o.grid_alpha = {2.0, 4.0};
  o.grid_p_scale = {0.5, 1.0};
  o.grid_d_scale = {1.0};
  o.jobs = 2;
  o.deploy_dir = std::string(EXO_SOURCE_DIR) + "/deploy";
  return o;
}

const char* const kChanges[] = {"model_error", "payload", "cadence", "pilot"};
const char* const kControllers[] = {"fixed_tuned_before", "online", "frozen_at_change",
                                    "fixed_tuned_after"};

TEST(AdaptationExperiment, JsonHasTheDocumentedShapeAndTheOracleWinsItsTuningWalk) {
  const AdaptationOptions o = short_options();
  const auto j = adaptation_json(run_adaptation(o));
  ASSERT_TRUE(j.contains("changes"));
  EXPECT_EQ(j["changes"].size(), 4u);
  for (const char* change : kChanges) {
    SCOPED_TRACE(change);
    ASSERT_TRUE(j["changes"].contains(change));
    const auto& c = j["changes"][change];
    for (const char* controller : kControllers) {
      SCOPED_TRACE(controller);
      ASSERT_TRUE(c[controller].is_number());
      EXPECT_GT(c[controller].get<double>(), 0.0);
      EXPECT_TRUE(c["rms_interaction_torque_nm"][controller].is_number());
      EXPECT_TRUE(c["nmse_std"][controller].is_number());
      const auto& per_seed = c["per_seed"][controller];
      ASSERT_EQ(per_seed["nmse"].size(), 2u);
      ASSERT_EQ(per_seed["rms_interaction_torque_nm"].size(), 2u);
      double mean = 0.0;
      for (const auto& v : per_seed["nmse"]) mean += v.get<double>() / 2.0;
      EXPECT_DOUBLE_EQ(mean, c[controller].get<double>());
      for (const auto& d : per_seed["diverged"]) EXPECT_FALSE(d.get<bool>());
    }
    // The oracle is the grid's best on its own tuning walk, which includes the before-tuned gains.
    EXPECT_LE(c["tuning_walk_nmse"]["fixed_tuned_after"].get<double>(),
              c["tuning_walk_nmse"]["fixed_tuned_before"].get<double>());
    EXPECT_TRUE(c["goal"]["online_improvement_over_fixed_tuned_before"].is_number());
  }
  EXPECT_EQ(j["before"]["learner"]["nmse"].size(), 2u);
  EXPECT_EQ(j["tuning"]["grid_alpha"].size(), 2u);
}

TEST(AdaptationExperiment, FrozenEqualsOnlineWhenNoUpdatesRun) {
  AdaptationOptions o = short_options();
  o.seeds = 1;
  o.updates_per_step = 0;
  const AdaptationResult r = run_adaptation(o);
  for (const auto& c : r.changes) {
    SCOPED_TRACE(c.condition.name);
    EXPECT_EQ(c.online[0].nmse, c.frozen_at_change[0].nmse);  // bit for bit: same noise, same actor
    EXPECT_EQ(c.online[0].rms_interaction_nm, c.frozen_at_change[0].rms_interaction_nm);
  }
}

TEST(AdaptationExperiment, TheBranchesContinueThePreChangeLearnerAndOnlyOnlineLearns) {
  const HualexAssets assets = HualexAssets::load(std::string(EXO_SOURCE_DIR) + "/deploy");
  const auto before = adaptation_before_condition();
  const auto change = adaptation_changes()[0];
  HualexScenario pre = adaptation_scenario(before, 100, 4.0, 3.0);
  HualexScenario after = adaptation_scenario(change, 101, 3.0, 3.0);

  // The experiment copies the learner at the change; that must equal re-running the pre-change
  // walk.
  learning::DdpgAgent learner(hualex_ddpg_config(1));
  const auto pre_run = run_hualex(assets, pre, &learner);
  learning::DdpgAgent frozen_copy = learner;
  learning::DdpgAgent online_copy = learner;
  learning::DdpgAgent rerun(hualex_ddpg_config(1));
  const auto pre_rerun = run_hualex(assets, pre, &rerun);
  EXPECT_EQ(adaptation_score(pre_run).nmse, adaptation_score(pre_rerun).nmse);
  EXPECT_EQ(learner.update_count(), rerun.update_count());
  EXPECT_GT(learner.update_count(), 0);

  after.updates_per_rl_step = 0;
  const auto frozen = adaptation_score(run_hualex(assets, after, &frozen_copy));
  const auto frozen_rerun = adaptation_score(run_hualex(assets, after, &rerun));
  EXPECT_EQ(frozen.nmse, frozen_rerun.nmse);
  EXPECT_EQ(frozen_copy.update_count(), learner.update_count());      // frozen: no update ran
  EXPECT_EQ(frozen_copy.exploration_std(), rerun.exploration_std());  // the noise went on alike

  after.updates_per_rl_step = kHualexUpdatesPerRlStep;
  const auto online = adaptation_score(run_hualex(assets, after, &online_copy));
  EXPECT_GT(online_copy.update_count(), learner.update_count());
  EXPECT_EQ(online_copy.exploration_std(), frozen_copy.exploration_std());
  EXPECT_NE(online.nmse, frozen.nmse);  // the updates changed the actions
}

// The two conditions the plant and the pilot gained for this experiment.
TEST(AdaptationExperiment, PayloadAndCadenceChangeThePlantAndThePilot) {
  const HualexAssets assets = HualexAssets::load(std::string(EXO_SOURCE_DIR) + "/deploy");
  const auto pilot = hualex::standard_pilot(hualex::PilotId::kB);
  const auto identified = hualex::scale_to_pilot(assets.nominal_exo, pilot);
  HualexPlantConfig config;
  config.model_error = 0.0;
  config.max_duration_s = 5.0;
  config.pilot_motion.speed_change_factor = 1.0;
  const HualexPlant nominal(identified, pilot, assets.gait_data, config);
  config.payload_kg = 10.0;
  config.pilot_motion.cadence_factor = 1.3;
  const HualexPlant changed(identified, pilot, assets.gait_data, config);
  EXPECT_NEAR(changed.true_model().backpack.mass_kg - nominal.true_model().backpack.mass_kg, 10.0,
              1e-12);
  EXPECT_NEAR(changed.body_weight_n() - nominal.body_weight_n(),
              10.0 * hualex::kStandardGravity_m_s2, 1e-9);
  EXPECT_NEAR(changed.pilot().nominal_frequency_hz(1.0),
              1.3 * nominal.pilot().nominal_frequency_hz(1.0), 1e-12);
  EXPECT_NEAR(changed.walking_speed_m_s(), 1.3 * nominal.walking_speed_m_s(), 1e-9);

  config.payload_kg = -1.0;
  EXPECT_THROW(HualexPlant(identified, pilot, assets.gait_data, config), std::invalid_argument);
  config.payload_kg = 0.0;
  config.pilot_motion.cadence_factor = 0.0;
  EXPECT_THROW(HualexPlant(identified, pilot, assets.gait_data, config), std::invalid_argument);
}

// The oracle has no gains the learner could not choose: the default grid lies inside the HUALEX
// learner's action box, and a grid point outside it is rejected naming the point and the box.
TEST(AdaptationExperiment, TheTuningGridStaysInsideTheLearnersActionBox) {
  AdaptationOptions o;
  EXPECT_NO_THROW(o.validate());
  o.grid_alpha = {2.0, 10.0};
  try {
    o.validate();
    ADD_FAILURE() << "alpha 10 (the box ends at 8) was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("alpha 10"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("action box"), std::string::npos) << e.what();
  }
  o = AdaptationOptions{};
  o.grid_d_scale = {5.0};  // hip D 10 > 8
  EXPECT_THROW(o.validate(), std::invalid_argument);
}

// --learner-set and the reward weights: the changes reach the learner (both branches and the
// pre-change walk), not the fixed gains; the box the settings leave is the one the grid is checked
// against; a bad setting or weight is refused.
TEST(AdaptationExperiment, LearnerSettingsChangeTheLearnerOnlyAndMoveTheBoxTheGridIsCheckedIn) {
  AdaptationOptions o = short_options();
  o.seeds = 1;
  const AdaptationResult plain = run_adaptation(o);
  o.learner_settings = {"reward_scale=1", "exploration_std_final=0.01"};
  o.reward_k2 = 0.5;
  EXPECT_EQ(o.learner_config(1).reward_scale, 1.0);
  EXPECT_EQ(o.learner_config(1).exploration_std_final, 0.01);
  EXPECT_EQ(o.learner_config(1).action_high[1], hualex_ddpg_config(1).action_high[1]);
  const AdaptationResult changed = run_adaptation(o);
  EXPECT_NE(changed.learner_before_change[0].nmse, plain.learner_before_change[0].nmse);
  for (size_t c = 0; c < plain.changes.size(); ++c) {
    SCOPED_TRACE(plain.changes[c].condition.name);
    EXPECT_EQ(changed.changes[c].fixed_tuned_before[0].nmse,
              plain.changes[c].fixed_tuned_before[0].nmse);
    EXPECT_EQ(changed.changes[c].fixed_tuned_after[0].nmse,
              plain.changes[c].fixed_tuned_after[0].nmse);
    EXPECT_NE(changed.changes[c].online[0].nmse, plain.changes[c].online[0].nmse);
    EXPECT_NE(changed.changes[c].frozen_at_change[0].nmse,
              plain.changes[c].frozen_at_change[0].nmse);
  }
  const auto j = adaptation_json(changed);
  EXPECT_EQ(j["learner_settings"]["reward_scale"].get<double>(), 1.0);
  EXPECT_EQ(j["learner_settings"]["exploration_std_final"].get<double>(), 0.01);
  EXPECT_TRUE(adaptation_json(plain)["learner_settings"].empty());
  EXPECT_EQ(j["reward_weights"]["k1"].get<double>(), 1.0);
  EXPECT_EQ(j["reward_weights"]["k2"].get<double>(), 0.5);
  EXPECT_EQ(adaptation_json(plain)["reward_weights"]["k2"].get<double>(), 2.0);

  // The short grid's largest P is the hip's 60: a box of P <= 50 no longer holds it, 60 does.
  o.learner_settings = {"p_max=50"};
  try {
    o.validate();
    ADD_FAILURE() << "a grid outside the changed box was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("P 60, outside the learner's action box [0, 50]"),
              std::string::npos)
        << e.what();
  }
  o.learner_settings = {"p_max=60"};
  EXPECT_NO_THROW(o.validate());
  o.learner_settings = {"p_maximum=5"};
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o.learner_settings.clear();
  o.reward_k1 = 0.0;
  o.reward_k2 = 0.0;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o.reward_k2 = std::nan("");
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o.reward_k2 = 1.0;
  EXPECT_NO_THROW(o.validate());
}

}  // namespace
}  // namespace exo::sim
