#pragma once
// The learner options that exo-sim's HUALEX experiments share: the reward weights and the preset
// changes (--learner-set), with one help text and one range each.
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "controller/controller_core.hpp"
#include "learning/presets.hpp"

namespace exo::sim {

// --reward-k1, --reward-k2 (defaults the paper's 1 and 2, each in [0, 1e6]) and --learner-set
// FIELD=VALUE (repeatable). `score_note` says in --reward-k1's help what the experiment scores,
// `set_note` in --learner-set's what else a setting must respect. Whether the weights are usable
// (controller::reward_weights_error) or a setting is valid is the experiment's check (a usage
// error before anything runs).
inline void add_learner_options(CLI::App& app, double& reward_k1, double& reward_k2,
                                std::vector<std::string>& learner_settings,
                                const std::string& score_note, const std::string& set_note) {
  app.add_option("--reward-k1", reward_k1,
                 "weight of e^2 in the learner's reward -(k1 e^2 + k2 e'^2) (" + score_note + ")")
      ->check(CLI::Range(0.0, 1e6))
      ->default_str(controller::reward_weight_text(controller::kPaperRewardK1));
  app.add_option("--reward-k2", reward_k2, "weight of e'^2 in the learner's reward")
      ->check(CLI::Range(0.0, 1e6))
      ->default_str(controller::reward_weight_text(controller::kPaperRewardK2));
  app.add_option("--learner-set", learner_settings,
                 "change one setting of the HUALEX learner preset, FIELD=VALUE (repeatable; the "
                 "last of a field wins), " +
                     set_note + "; the fields: " + learning::ddpg_setting_list());
}

}  // namespace exo::sim
