// Learning on the demo's default path (HUALEX, pilot B, flat ground, real time, seven processes
// over DDS and the loopback CAN bus, `deploy/exo-demo` as a user runs it) earns its place: run
// twice with the same seed — learning, and the control run `--frozen-learner` (the same initial
// actor and the same exploration-noise schedule, no updates) — and the learning run
//   (i)  beats its own first half in its second half, and
//   (ii) beats the frozen run over the second half of both runs,
// where "beats" is the team's rule: BOTH a smaller tracking error (the mean over the four joints of
// their nMSE) AND a pilot who works less (the RMS interaction torque over the four joints). The
// halves are the monitor's (summary.json: nmse_first_half / nmse_second_half,
// rms_interaction_torque_nm_first_half / _second_half, the simulation's 1 kHz truth).
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const std::string kRoot = EXO_SOURCE_DIR;
const std::string kBuild = EXO_BINARY_DIR;

// 120 s per run, twice the demo's default. At 60 s the claim held in 6 of 7 runs on seed 1: the
// learning run's second half (30-60 s) varied from 10.9 to 12.3 N m between runs, the frozen
// run's from 11.6 to 12.0, and a margin of 0.4-1 N m was lost once. Over 60-120 s the learner has
// learned twice as long: seed 1 won 4 of 4 pairs (2026-12-25; learning 10.53-10.85 N m against
// frozen 11.62-11.66, 22-29 % lower nMSE), but one of two seed-2 pairs lost to a ~10 s excursion
// of the learned gains (README, "HUALEX learning on the cluster"), so the test stays opt-in.
// ~4.5 min.
constexpr int kDurationS = 120;
constexpr int kSeed = 1;

// Domains 160.. + index like test_cluster: 177 and 178 by default (free: README, "Tests").
uint32_t domain_for(int index) {
  const char* base = std::getenv("EXO_TEST_DOMAIN_BASE");
  return static_cast<uint32_t>((base ? std::atoi(base) : 100) + 60 + index);
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string diagnostics(const fs::path& out) {
  std::string text = "demo stderr:\n" + slurp(out / "demo.stderr") + "\n";
  for (const char* name : {"exo-controller", "exo-learner", "exo-sim-nodes", "exo-monitor"}) {
    const std::string log = slurp(out / "logs" / (std::string(name) + ".log"));
    text += std::string(name) + " (last lines):\n" + log.substr(log.size() > 1500 ? log.size() - 1500 : 0) + "\n";
  }
  return text;
}

struct DemoRun {
  int rc = -1;
  json summary;
  fs::path out;
};

DemoRun run_demo(const std::string& args, const std::string& name, uint32_t domain) {
  DemoRun run;
  run.out = fs::path(kBuild) / "test-output/cluster_hualex_learning" / name;
  fs::remove_all(run.out);
  fs::create_directories(run.out);
  const std::string cmd = kRoot + "/deploy/exo-demo --build-dir " + kBuild + " --out " + run.out.string() +
                          " --plant hualex --duration " + std::to_string(kDurationS) + " --seed " +
                          std::to_string(kSeed) + " --domain " + std::to_string(domain) + " " + args + " > " +
                          (run.out / "demo.stdout").string() + " 2> " + (run.out / "demo.stderr").string();
  const int status = std::system(cmd.c_str());
  run.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(run.out / "summary.json");
  run.summary = in ? json::parse(in, nullptr, false) : json::object();
  return run;
}

// One half of a run over the four joints: the mean of their nMSE and the RMS of their interaction
// torques (sqrt of the mean of the squared per-joint RMS: the joints' samples are equally many).
struct Score {
  double nmse = NAN;
  double rms_interaction_nm = NAN;
};

Score score(const json& s, const std::string& half) {
  Score r;
  const json& nmse = s.at("nmse_" + half);
  const json& tau = s.at("rms_interaction_torque_nm_" + half);
  if (nmse.size() != 4 || tau.size() != 4) return r;
  double nmse_sum = 0, tau_sq = 0;
  for (const char* joint : {"left_hip", "left_knee", "right_hip", "right_knee"}) {
    if (!nmse.at(joint).is_number() || !tau.at(joint).is_number()) return r;
    nmse_sum += nmse.at(joint).get<double>();
    tau_sq += std::pow(tau.at(joint).get<double>(), 2);
  }
  r.nmse = nmse_sum / 4;
  r.rms_interaction_nm = std::sqrt(tau_sq / 4);
  return r;
}

// A "key=<unsigned>" field of the last line of a process's log that has it; -1: none.
long long log_field(const fs::path& out, const char* process, const std::string& key) {
  const std::string log = slurp(out / "logs" / (std::string(process) + ".log"));
  const std::size_t at = log.rfind(" " + key + "=");
  if (at == std::string::npos) return -1;
  return std::atoll(log.c_str() + at + key.size() + 2);
}

// The fraction of the controller's commands that were enable=false (its stopped line: "stopped: N
// commands (M disabled)"); -1: no such line.
double disabled_fraction(const fs::path& out) {
  const std::string log = slurp(out / "logs" / "exo-controller.log");
  const std::size_t at = log.rfind("stopped: ");
  unsigned long long commands = 0, disabled = 0;
  if (at == std::string::npos ||
      std::sscanf(log.c_str() + at, "stopped: %llu commands (%llu disabled)", &commands,
                  &disabled) != 2 ||
      commands == 0) {
    return -1;
  }
  return static_cast<double>(disabled) / static_cast<double>(commands);
}

// The controller's stopped line: "rewards: T samples from the truth, P from the prediction, ...".
// The fraction of the rewarded samples whose truth (SimTruth, by sample index) the controller had:
// the in-process learning this path must match is scored on the truth only. -1: no such line.
double truth_fraction(const fs::path& out) {
  const std::string log = slurp(out / "logs" / "exo-controller.log");
  const std::size_t at = log.rfind("rewards: ");
  if (at == std::string::npos) return -1;
  unsigned long long truth = 0, prediction = 0;
  if (std::sscanf(log.c_str() + at,
                  "rewards: %llu samples from the truth, %llu from the prediction", &truth,
                  &prediction) != 2 ||
      truth + prediction == 0) {
    return -1;
  }
  return static_cast<double>(truth) / static_cast<double>(truth + prediction);
}

void print_joints(const char* label, const json& s) {
  std::printf("  %s:", label);
  for (const char* joint : {"left_hip", "left_knee", "right_hip", "right_knee"}) {
    std::printf(" %s nMSE %.5f/%.5f tau %.2f/%.2f N m;", joint, s["nmse_first_half"][joint].get<double>(),
                s["nmse_second_half"][joint].get<double>(),
                s["rms_interaction_torque_nm_first_half"][joint].get<double>(),
                s["rms_interaction_torque_nm_second_half"][joint].get<double>());
  }
  std::printf(" (1st/2nd half)\n");
}

}  // namespace

TEST(ClusterHualexLearning, SecondHalfBeatsTheFirstAndTheFrozenActorRun) {
  const DemoRun learning = run_demo("", "learning", domain_for(17));
  ASSERT_EQ(learning.rc, 0) << diagnostics(learning.out);
  const DemoRun frozen = run_demo("--frozen-learner", "frozen", domain_for(18));
  ASSERT_EQ(frozen.rc, 0) << diagnostics(frozen.out);

  // The two runs are what they claim to be: same seed, one learning, one frozen; both ran the
  // learner's policy (not the default gains) and the frozen learner never updated.
  const json& l = learning.summary;
  const json& f = frozen.summary;
  ASSERT_TRUE(l.contains("learner_run") && f.contains("learner_run")) << l.dump() << "\n" << f.dump();
  EXPECT_EQ(l["learner_run"]["mode"], "learning") << l["learner_run"].dump();
  EXPECT_EQ(f["learner_run"]["mode"], "frozen") << f["learner_run"].dump();
  EXPECT_EQ(l["learner_run"]["seed"], kSeed);
  EXPECT_EQ(f["learner_run"]["seed"], kSeed);
  // Both with the preset as it is (the claim is the preset's).
  EXPECT_EQ(l["learner_run"]["preset_changes"], nlohmann::json::object())
      << l["learner_run"].dump();
  EXPECT_EQ(f["learner_run"]["preset_changes"], nlohmann::json::object())
      << f["learner_run"].dump();
  ASSERT_TRUE(l["learner"].is_object() && f["learner"].is_object()) << diagnostics(frozen.out);
  EXPECT_GT(l["learner"]["updates"].get<double>(), 0);
  EXPECT_EQ(f["learner"]["updates"].get<double>(), 0);
  EXPECT_GT(f["learner"]["transitions_received"].get<double>(), 0);  // it was fed, it only did not learn
  EXPECT_EQ(l["policy_source_last"], "learned");
  EXPECT_EQ(f["policy_source_last"], "learned");  // the frozen initial actor, not the default gains

  // The reward is the in-process one. The gateway's sample index is the simulation's: its last
  // published index is the nodes' last step (before the fix it ran 4-18 ahead per 60 s run, one per
  // watchdog episode, and the controller found the truth of 2-22 of ~58 000 samples); and the
  // controller found the truth of nearly every sample. Measured with the fix: 98.0-98.95 %; the
  // rest are truths that were not in the controller's ring when its state was used (README).
  for (const DemoRun* run : {&learning, &frozen}) {
    const long long steps = log_field(run->out, "exo-sim-nodes", "steps");
    const long long last_index = log_field(run->out, "exo-gateway", "last_sample_index");
    const double truth = truth_fraction(run->out);
    std::printf(
        "%s: nodes' steps %lld, gateway's last sample index %lld, rewards from the truth %.2f %%\n",
        run->out.filename().c_str(), steps, last_index, 100 * truth);
    ASSERT_GT(steps, 0) << diagnostics(run->out);
    EXPECT_LE(std::llabs(last_index - steps), 1) << diagnostics(run->out);
    EXPECT_GE(truth, 0.95) << diagnostics(run->out);
    // A comparison, not a safety test: a run whose controller spent more than 5 % of its commands
    // disabled (a latched safety fault, e.g. "joint velocity above the fault limit" after a stall
    // of the loaded machine) did not run its policy, and proves nothing either way.
    const double disabled = disabled_fraction(run->out);
    std::printf("  commands disabled %.2f %%\n", 100 * disabled);
    EXPECT_GE(disabled, 0.0) << diagnostics(run->out);
    EXPECT_LE(disabled, 0.05) << "the controller did not run its policy: " << diagnostics(run->out);
  }

  const Score l1 = score(l, "first_half"), l2 = score(l, "second_half");
  const Score f1 = score(f, "first_half"), f2 = score(f, "second_half");
  std::printf("HUALEX cluster, seed %d, %d s: mean nMSE / RMS interaction (N m), first -> second half\n", kSeed,
              kDurationS);
  std::printf("  learning: %.5f / %.2f -> %.5f / %.2f (%llu updates)\n", l1.nmse, l1.rms_interaction_nm, l2.nmse,
              l2.rms_interaction_nm, static_cast<unsigned long long>(l["learner"]["updates"].get<double>()));
  std::printf("  frozen:   %.5f / %.2f -> %.5f / %.2f\n", f1.nmse, f1.rms_interaction_nm, f2.nmse,
              f2.rms_interaction_nm);
  print_joints("learning", l);
  print_joints("frozen", f);
  ASSERT_TRUE(std::isfinite(l1.nmse) && std::isfinite(l2.nmse) && std::isfinite(f2.nmse)) << l.dump();

  // (i) The learning run gets better: its second half beats its first.
  EXPECT_LT(l2.nmse, l1.nmse);
  EXPECT_LT(l2.rms_interaction_nm, l1.rms_interaction_nm);
  // (ii) Learning beats not learning: over the second half, the learning run beats the frozen one.
  EXPECT_LT(l2.nmse, f2.nmse);
  EXPECT_LT(l2.rms_interaction_nm, f2.rms_interaction_nm);
}
