// exo-sim as a user runs it: JSON output, files, and one-line usage errors with exit code 2.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <map>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "sim/exo_sim_process.hpp"

namespace {

using exo::sim_test::Result;

Result exo_sim(const std::string& args) { return exo::sim_test::exo_sim(args, "exo_sim_cli_test"); }

size_t lines(const std::string& s) {
  size_t n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

}  // namespace

TEST(ExoSimCli, JsonHasTheDocumentedFields) {
  const auto r = exo_sim("run --controller sac --alpha 4 --duration 5 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(lines(r.out), 1u) << "exactly one JSON object on stdout";
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"mse_rad2", "nmse", "rms_interaction_torque_nm", "max_abs_torque_nm",
                          "sim_seconds", "steps", "wall_seconds"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["steps"].get<int>(), 5000);
  EXPECT_DOUBLE_EQ(j["sim_seconds"].get<double>(), 5.0);
}

TEST(ExoSimCli, SacInteractionTorqueClearlyBelowNone) {
  const auto none = nlohmann::json::parse(exo_sim("run --controller none --json").out);
  const auto sac = nlohmann::json::parse(exo_sim("run --controller sac --alpha 4 --json").out);
  EXPECT_LT(sac["rms_interaction_torque_nm"].get<double>(),
            0.5 * none["rms_interaction_torque_nm"].get<double>());
}

TEST(ExoSimCli, WritesCsvAndPlot) {
  const std::string csv = std::string(EXO_BINARY_DIR) + "/cli_test_run.csv";
  const std::string png = std::string(EXO_BINARY_DIR) + "/cli_test_run.png";
  std::remove(csv.c_str());
  std::remove(png.c_str());
  const auto r = exo_sim("run --pilot variable --duration 2 --csv " + csv + " --plot " + png);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  EXPECT_NE(header.find("pilot_angle_rad"), std::string::npos);
  EXPECT_NE(header.find("interaction_torque_nm"), std::string::npos);
  size_t rows = 0;
  for (std::string line; std::getline(in, line);) ++rows;
  EXPECT_EQ(rows, 2000u);
  const cv::Mat image = cv::imread(png);
  ASSERT_FALSE(image.empty());
  EXPECT_GT(image.cols, 400);
  // Five panels: angles, torques, RMS torque and RMS error per 1 s cycle, gains.
  EXPECT_EQ(image.rows, 48 + 5 * 320);
}

TEST(ExoSimCli, LearningRunPlotIsDrawnBesideTheDefaultGains) {
  const std::string png = std::string(EXO_BINARY_DIR) + "/cli_test_learn.png";
  std::remove(png.c_str());
  const auto r = exo_sim("run --learn --duration 3 --plot " + png);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const cv::Mat image = cv::imread(png);
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.rows, 48 + 5 * 320);
  // The RMS panels carry a second (dashed) series in the second palette colour (orange,
  // BGR 14 127 255 in the default palette), which a plot without the baseline lacks there.
  const int top = 48 + 2 * 320, height = 2 * 320;
  cv::Mat panels = image(cv::Rect(0, top, image.cols, height)), mask;
  cv::inRange(panels, cv::Scalar(0, 107, 235), cv::Scalar(40, 147, 255), mask);
  EXPECT_GT(cv::countNonZero(mask), 500);  // a legend sample alone is ~120 pixels in two panels
}

TEST(ExoSimCli, OneDofLearnRunUpdatesTheTableB1LearnerOnline) {
  const auto r = exo_sim("run --learn --duration 3 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["learn"].get<bool>());
  // 300 RL steps x 4 updates, once the replay buffer holds a batch.
  EXPECT_GT(j["updates"].get<int>(), 0);
  EXPECT_LE(j["updates"].get<int>(), 1200);
  EXPECT_FALSE(j["diverged"].get<bool>());
  const auto fixed = nlohmann::json::parse(exo_sim("run --duration 3 --json").out);
  EXPECT_FALSE(fixed["learn"].get<bool>());
  EXPECT_FALSE(fixed.contains("updates"));
}

// --stability-check on the rig: the service's check in process. The same learner and noise meet
// a failing choice with nothing (report), the defaults (enforce) or the projected gains
// (project: one joint, so every violating RL step projects once); the runs differ from the first
// violation on.
TEST(ExoSimCli, OneDofStabilityCheckReportsEnforcesOrProjects) {
  const std::string base =
      "run --learn --duration 10 --seed 5 --alpha 2 --p 10 --d 0.5 --json --stability-check ";
  std::map<std::string, nlohmann::json> runs;
  for (const std::string check : {"report", "enforce", "project"}) {
    const auto r = exo_sim(base + check);
    ASSERT_EQ(r.exit_code, 0) << check << ": " << r.err;
    runs[check] = nlohmann::json::parse(r.out);
    EXPECT_EQ(runs[check]["stability_check"], check);
    EXPECT_GT(runs[check]["stability_violations"].get<int>(), 0)
        << check << ": the learner reaches the boundary";
  }
  EXPECT_EQ(runs["report"]["stability_projections"].get<int>(), 0);
  EXPECT_EQ(runs["enforce"]["stability_projections"].get<int>(), 0);
  EXPECT_EQ(runs["project"]["stability_projections"], runs["project"]["stability_violations"]);
  EXPECT_NE(runs["report"]["nmse"], runs["enforce"]["nmse"]);
  EXPECT_NE(runs["report"]["nmse"], runs["project"]["nmse"]);
  EXPECT_NE(runs["enforce"]["nmse"], runs["project"]["nmse"]);
  // The default is report, as the paper's experiments.
  const auto plain = nlohmann::json::parse(
      exo_sim("run --learn --duration 10 --seed 5 --alpha 2 --p 10 --d 0.5 --json").out);
  EXPECT_EQ(plain["stability_check"], "report");
  EXPECT_EQ(plain["nmse"], runs["report"]["nmse"]);
}

TEST(ExoSimCli, TheFeasibilityWeightReachesTheLearner) {
  const std::string base =
      "run --learn --duration 10 --seed 5 --alpha 2 --p 10 --d 0.5 --json "
      "--stability-check project";
  const auto off = exo_sim(base), on = exo_sim(base + " --feasibility-weight 10");
  ASSERT_EQ(off.exit_code, 0) << off.err;
  ASSERT_EQ(on.exit_code, 0) << on.err;
  const auto a = nlohmann::json::parse(off.out), b = nlohmann::json::parse(on.out);
  EXPECT_EQ(a["feasibility_weight"].get<double>(), 0.0);
  EXPECT_EQ(b["feasibility_weight"].get<double>(), 10.0);
  EXPECT_NE(a["nmse"], b["nmse"]);  // the term changed what the actor learned
  EXPECT_NE(a["stability_projections"], b["stability_projections"]);
}

// --learner-set changes the plant's learner preset for one run (as exo-learner's): the JSON lists
// what differs from the preset ({} for nothing), and the change is what the learner ran with.
TEST(ExoSimCli, LearnerSettingsReachTheLearnerAndTheJson) {
  for (const std::string plant : {"1dof", "hualex"}) {
    SCOPED_TRACE(plant);
    const std::string base = "run --plant " + plant + " --learn --duration 6 --seed 2 --json";
    const int preset_min_replay = plant == "hualex" ? 256 : 100;
    const auto plain = exo_sim(base);
    const auto changed =
        exo_sim(base + " --learner-set min_replay_size=400 --learner-set target_mix=0.2");
    const auto same =
        exo_sim(base + " --learner-set min_replay_size=" + std::to_string(preset_min_replay));
    ASSERT_EQ(plain.exit_code, 0) << plain.err;
    ASSERT_EQ(changed.exit_code, 0) << changed.err;
    ASSERT_EQ(same.exit_code, 0) << same.err;
    const auto a = nlohmann::json::parse(plain.out), b = nlohmann::json::parse(changed.out);
    const auto c = nlohmann::json::parse(same.out);
    EXPECT_EQ(a["learner_settings"], nlohmann::json::object());
    EXPECT_EQ(b["learner_settings"],
              nlohmann::json({{"min_replay_size", 400}, {"target_mix", 0.2}}));
    // Updates wait for 400 transitions instead of the preset's (HUALEX: 4 per RL step and 2
    // updates, 1dof: 1 and 4).
    const int per_step = plant == "hualex" ? 2 : 4,
              transitions_per_step = plant == "hualex" ? 4 : 1;
    EXPECT_GT(b["updates"].get<int>(), 0);
    EXPECT_EQ(a["updates"].get<int>() - b["updates"].get<int>(),
              per_step * ((400 - preset_min_replay) / transitions_per_step))
        << a["updates"] << " " << b["updates"];
    // The tracking (HUALEX: per joint) changed; the preset's own value is no change, the same run
    // bit for bit.
    const auto tracking = [&](const nlohmann::json& j) {
      return j.at(plant == "hualex" ? "joints" : "nmse");
    };
    EXPECT_NE(tracking(a), tracking(b));
    EXPECT_EQ(c["learner_settings"], nlohmann::json::object());
    EXPECT_EQ(tracking(c), tracking(a));
  }
}

TEST(ExoSimCli, EncoderBitsReachTheRunAndItsJson) {
  // HUALEX's encoders have 19 bits by default; 17 (the rig's) is coarser and costs SAC its goal.
  const auto coarse = exo_sim(
      "run --plant hualex --controller sac --alpha 4 --duration 8 --encoder-bits 17 --json");
  const auto fine = exo_sim("run --plant hualex --controller sac --alpha 4 --duration 8 --json");
  ASSERT_EQ(coarse.exit_code, 0) << coarse.err;
  ASSERT_EQ(fine.exit_code, 0) << fine.err;
  const auto c = nlohmann::json::parse(coarse.out), f = nlohmann::json::parse(fine.out);
  EXPECT_EQ(c["encoder_bits"].get<int>(), 17);
  EXPECT_EQ(f["encoder_bits"].get<int>(), 19);
  EXPECT_LT(f["rms_interaction_torque_nm"].get<double>(),
            0.97 * c["rms_interaction_torque_nm"].get<double>());
  const auto rig = exo_sim("run --duration 2 --encoder-bits 20 --json");
  ASSERT_EQ(rig.exit_code, 0) << rig.err;
  EXPECT_EQ(nlohmann::json::parse(rig.out)["encoder_bits"].get<int>(), 20);
}

// --can-link runs the CAN link as the lock-step cluster does (the cluster test holds the two equal
// bit for bit): another run (plantar frames at 100 Hz, one sample late; the torque rounded).
TEST(ExoSimCli, CanLinkReachesTheRunAndItsJson) {
  const auto direct = exo_sim("run --plant hualex --controller sac --alpha 4 --duration 8 --json");
  const auto linked =
      exo_sim("run --plant hualex --controller sac --alpha 4 --duration 8 --can-link --json");
  ASSERT_EQ(direct.exit_code, 0) << direct.err;
  ASSERT_EQ(linked.exit_code, 0) << linked.err;
  const auto d = nlohmann::json::parse(direct.out), l = nlohmann::json::parse(linked.out);
  EXPECT_FALSE(d["can_link"].get<bool>());
  EXPECT_TRUE(l["can_link"].get<bool>());
  EXPECT_NE(l["rms_interaction_torque_nm"].get<double>(),
            d["rms_interaction_torque_nm"].get<double>());
  const auto text = exo_sim("run --plant hualex --duration 1 --can-link");
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("CAN link"), std::string::npos) << text.out;
}

TEST(ExoSimCli, UsageErrorsAreOneLineAndExitTwo) {
  for (const std::string args : {"run --bogus",
                                 "run --alpha 0.5",
                                 "run --controller pid",
                                 "run --duration -1",
                                 "run --model-error 5",
                                 "run --seed abc",
                                 "run --csv /nonexistent-dir/x.csv",
                                 "run --plot /nonexistent-dir/x.png",
                                 "run --learn --controller sac",
                                 "run --updates-per-step 2",
                                 "run --terrain flat",
                                 "frobnicate",
                                 "",
                                 "run --stability-check off",
                                 "run --encoder-bits 9",
                                 "run --feasibility-weight 10",
                                 "run --plant hualex --learn --feasibility-weight 10",
                                 "run --learn --feasibility-weight -1",
                                 "run --plant hualex --encoder-bits 25",
                                 "run --plant hualex --stability-check project",
                                 "run --can-link",
                                 "run --learner-set target_mix=0.1",
                                 "run --learn --learner-set target_mix=2",
                                 "run --plant hualex --learn --learner-set actor_update_interval=0",
                                 "run --plant hualex --learn --learner-set bogus=1",
                                 "run --plant hualex --can-link --encoder-bits 20",
                                 "experiment adaptation --seeds 0",
                                 "experiment adaptation --bogus",
                                 "experiment adaptation --before -5",
                                 "experiment adaptation --seed 0",
                                 "experiment adaptation --out /dev/null/figures",
                                 "experiment adaptation --jobs x",
                                 "experiment adaptation --learner-set p_maximum=5",
                                 "experiment adaptation --learner-set reward_scale=0",
                                 "experiment adaptation --learner-set p_max=50",
                                 "experiment adaptation --reward-k1 0 --reward-k2 0",
                                 "experiment adaptation --reward-k2 -1"}) {
    const auto r = exo_sim(args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_EQ(lines(r.err), 1u) << args << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << args;
  }
}

TEST(ExoSimCli, HelpExitsZero) {
  const auto r = exo_sim("run --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("--controller"), std::string::npos);
  const auto adaptation = exo_sim("experiment adaptation --help");
  EXPECT_EQ(adaptation.exit_code, 0);
  EXPECT_NE(adaptation.out.find("--seeds"), std::string::npos);
  EXPECT_NE(adaptation.out.find("--learner-set"), std::string::npos);
  EXPECT_NE(adaptation.out.find("reward_scale"), std::string::npos) << "the fields are listed";
}

// The refusal of a setting that shrinks the action box below the tuning grid names the point.
TEST(ExoSimCli, AdaptationRefusesALearnerBoxTheTuningGridLeaves) {
  const auto r = exo_sim("experiment adaptation --learner-set p_max=50");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("outside the learner's action box [0, 50]"), std::string::npos) << r.err;
}
