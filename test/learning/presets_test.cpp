// The presets' settings changed one at a time (apply_ddpg_setting, for `exo-sim experiment
// table-c1 --learner-set`): each field lands where its name says, the rest of the preset is left
// as it was, and a bad assignment is refused with a message naming it, leaving the config alone.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "learning/presets.hpp"

namespace exo::learning {
namespace {

std::string refusal(DdpgConfig& config, const std::string& assignment) {
  try {
    apply_ddpg_setting(config, assignment);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  ADD_FAILURE() << assignment << " was accepted";
  return {};
}

TEST(LearningPresets, EachSettingLandsInItsFieldAndNothingElseChanges) {
  const DdpgConfig preset = hualex_ddpg_config(7);
  DdpgConfig c = preset;
  EXPECT_EQ(apply_ddpg_setting(c, "p_max=200"), "p_max");
  EXPECT_EQ(c.action_high[1], 200.0);
  EXPECT_EQ(c.action_high[0], preset.action_high[0]);
  EXPECT_EQ(c.action_high[2], preset.action_high[2]);
  EXPECT_EQ(c.reward_scale, preset.reward_scale);
  apply_ddpg_setting(c, "reward_scale=1");
  apply_ddpg_setting(c, "state_scale_theta_ddot=150");
  apply_ddpg_setting(c, "batch_size=32");
  apply_ddpg_setting(c, "discount=0.95");
  apply_ddpg_setting(c, "alpha_max=6");
  apply_ddpg_setting(c, "d_max=4");
  apply_ddpg_setting(c, "exploration_correlation=0.5");
  EXPECT_EQ(c.reward_scale, 1.0);
  EXPECT_EQ(c.state_scale[2], 150.0);
  EXPECT_EQ(c.state_scale[0], preset.state_scale[0]);
  EXPECT_EQ(c.state_scale[3], preset.state_scale[3]);  // the joint feature's scale
  EXPECT_EQ(c.batch_size, 32);
  EXPECT_EQ(c.discount, 0.95);
  EXPECT_EQ(c.action_high[0], 6.0);
  EXPECT_EQ(c.action_high[2], 4.0);
  EXPECT_EQ(c.exploration_correlation, 0.5);
  EXPECT_EQ(c.seed, preset.seed);
  EXPECT_EQ(c.actor_learning_rate, preset.actor_learning_rate);
  // Every listed field is accepted with a value valid for it.
  for (const std::string& name : ddpg_setting_names()) {
    DdpgConfig d = preset;
    const std::string value =
        name == "discount" || name == "target_mix" || name == "exploration_correlation"
            ? "0.5"
            : (name == "alpha_max" ? "5" : "64");
    EXPECT_EQ(apply_ddpg_setting(d, name + "=" + value), name);
  }
}

TEST(LearningPresets, ABadAssignmentIsRefusedNamingItAndChangesNothing) {
  const DdpgConfig preset = hualex_ddpg_config(7);
  DdpgConfig c = preset;
  const std::string unknown = refusal(c, "p_maximum=5");
  EXPECT_NE(unknown.find("unknown field 'p_maximum'"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("reward_scale"), std::string::npos)
      << "the known fields are listed: " << unknown;
  EXPECT_NE(unknown.find("(known: " + ddpg_setting_list() + ")"), std::string::npos) << unknown;
  const std::string list = ddpg_setting_list();
  EXPECT_EQ(list.rfind(ddpg_setting_names().front() + ", ", 0), 0u) << list;
  EXPECT_EQ(std::count(list.begin(), list.end(), ','),
            static_cast<long>(ddpg_setting_names().size()) - 1)
      << list;
  EXPECT_NE(refusal(c, "p_max").find("expected FIELD=VALUE"), std::string::npos);
  EXPECT_NE(refusal(c, "p_max=abc").find("'abc' is not a finite number"), std::string::npos);
  EXPECT_NE(refusal(c, "p_max=").find("is not a finite number"), std::string::npos);
  EXPECT_NE(refusal(c, "p_max=nan").find("is not a finite number"), std::string::npos);
  EXPECT_NE(refusal(c, "p_max=1e999").find("is not a finite number"), std::string::npos);
  EXPECT_NE(refusal(c, "batch_size=1.5").find("not a whole number"), std::string::npos);
  // Valid numbers the config cannot take: DdpgConfig::validate()'s reason.
  EXPECT_NE(refusal(c, "reward_scale=0").find("reward_scale must be finite and positive"),
            std::string::npos);
  EXPECT_NE(refusal(c, "discount=1").find("discount must be in [0, 1)"), std::string::npos);
  EXPECT_NE(refusal(c, "p_max=0").find("action_low < action_high"), std::string::npos);
  EXPECT_NE(refusal(c, "batch_size=0").find("batch_size"), std::string::npos);
  EXPECT_NE(refusal(c, "actor_update_interval=0").find("actor_update_interval must be >= 1"),
            std::string::npos);
  EXPECT_NE(refusal(c, "target_policy_noise=-0.1").find("target_policy_noise must be finite"),
            std::string::npos);
  EXPECT_NE(refusal(c, "target_noise_clip=0").find("target_noise_clip must be finite and positive"),
            std::string::npos);
  // The message names the assignment, and the refused changes left the config as it was.
  EXPECT_NE(refusal(c, "reward_scale=-2").find("learner setting 'reward_scale=-2'"),
            std::string::npos);
  EXPECT_EQ(c.reward_scale, preset.reward_scale);
  EXPECT_EQ(c.action_high[1], preset.action_high[1]);
  EXPECT_EQ(c.batch_size, preset.batch_size);
  EXPECT_EQ(c.discount, preset.discount);
}

// What a learner changed from its preset, as its log line and a run's summary name it: every
// setting that differs, in the list's order, printed as an assignment that reads back to it.
TEST(LearningPresets, TheChangesFromThePresetAreListedInOrderAndReadBack) {
  const DdpgConfig preset = hualex_ddpg_config(7);
  EXPECT_TRUE(ddpg_setting_changes(preset, preset).empty());
  DdpgConfig c = preset;
  apply_ddpg_setting(c, "target_policy_noise=0.2");
  apply_ddpg_setting(c, "target_mix=0.1");
  apply_ddpg_setting(c, "p_max=150");
  apply_ddpg_setting(c, "actor_update_interval=2");
  apply_ddpg_setting(c, "critic_learning_rate=0.0003");
  apply_ddpg_setting(c, "reward_scale", preset.reward_scale);  // set to the preset's: no change
  const std::vector<std::pair<std::string, double>> expected = {{"target_mix", 0.1},
                                                                {"critic_learning_rate", 3e-4},
                                                                {"p_max", 150.0},
                                                                {"actor_update_interval", 2.0},
                                                                {"target_policy_noise", 0.2}};
  EXPECT_EQ(ddpg_setting_changes(preset, c), expected);
  const std::string text = ddpg_setting_changes_text(preset, c);
  EXPECT_EQ(text,
            "target_mix=0.1 critic_learning_rate=0.0003 p_max=150 actor_update_interval=2 "
            "target_policy_noise=0.2");
  EXPECT_EQ(ddpg_setting_changes_text(preset, preset), "none");
  DdpgConfig again = preset;  // the text reads back, one assignment per word
  std::istringstream words(text);
  for (std::string word; words >> word;) apply_ddpg_setting(again, word);
  EXPECT_TRUE(ddpg_setting_changes(c, again).empty());
  EXPECT_EQ(ddpg_setting_changes(c, preset).size(), expected.size());  // and back
  // The seed is not a setting: two seeds' presets differ in nothing listed.
  EXPECT_TRUE(ddpg_setting_changes(hualex_ddpg_config(1), hualex_ddpg_config(2)).empty());
}

// exo-learner's keys: a field and a number already parsed take the same way, with the same
// validation and the same refusals.
TEST(LearningPresets, AParsedValueTakesTheSameWayAndIsRefusedTheSameWay) {
  const DdpgConfig preset = hualex_ddpg_config(7);
  DdpgConfig by_text = preset, by_value = preset;
  apply_ddpg_setting(by_text, "p_max=150");
  apply_ddpg_setting(by_value, "p_max", 150.0);
  apply_ddpg_setting(by_text, "critic_learning_rate=0.0003");
  apply_ddpg_setting(by_value, "critic_learning_rate", 3e-4);
  apply_ddpg_setting(by_text, "batch_size=128");
  apply_ddpg_setting(by_value, "batch_size", 128.0);
  EXPECT_EQ(by_value.action_high[1], by_text.action_high[1]);
  EXPECT_EQ(by_value.critic_learning_rate, by_text.critic_learning_rate);
  EXPECT_EQ(by_value.batch_size, by_text.batch_size);
  EXPECT_EQ(by_value.action_high[1], 150.0);
  EXPECT_EQ(by_value.batch_size, 128);

  DdpgConfig c = preset;
  const auto refused = [&](const std::string& field, double value) -> std::string {
    try {
      apply_ddpg_setting(c, field, value);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    ADD_FAILURE() << field << "=" << value << " was accepted";
    return {};
  };
  EXPECT_NE(refused("actor_learning_rate", 0.0).find("learning rates must be positive"),
            std::string::npos);
  EXPECT_NE(refused("p_max", 0.0).find("learner setting 'p_max=0'"), std::string::npos);
  EXPECT_NE(refused("batch_size", 2.5).find("not a whole number"), std::string::npos);
  EXPECT_NE(refused("discount", std::nan("")).find("not a finite number"), std::string::npos);
  EXPECT_NE(refused("p_maximum", 5.0).find("unknown field 'p_maximum'"), std::string::npos);
  EXPECT_EQ(c.actor_learning_rate, preset.actor_learning_rate);
  EXPECT_EQ(c.action_high[1], preset.action_high[1]);
  EXPECT_EQ(c.batch_size, preset.batch_size);
}

}  // namespace
}  // namespace exo::learning
