#pragma once
// The learner options that exo-sim's HUALEX experiments share: the reward weights and the preset
// changes (--learner-set), with one help text and one range each.
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include <nlohmann/json.hpp>

#include "cli_error.hpp"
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

// `exo-sim run --learner-set`: the assignments applied to `config` in order (the last of a field
// wins); a refused one is a UsageError "--learner-set: <why>" (learning::apply_ddpg_setting's
// reason, naming the assignment).
inline void apply_learner_settings(learning::DdpgConfig& config,
                                   const std::vector<std::string>& settings) {
  try {
    for (const std::string& assignment : settings) learning::apply_ddpg_setting(config, assignment);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--learner-set: ") + e.what());
  }
}

// What a learner runs differently from its preset, by field ({} for nothing): a run's JSON.
inline nlohmann::json learner_settings_json(const learning::DdpgConfig& preset,
                                            const learning::DdpgConfig& config) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [name, value] : learning::ddpg_setting_changes(preset, config)) j[name] = value;
  return j;
}

}  // namespace exo::sim
