// Long experiments report progress on stderr only: a bar redrawn in place on a terminal, plain
// lines otherwise; stdout stays exactly the JSON or the markdown table.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "progress_reporter.hpp"

namespace {

using exo::sim::ProgressReporter;

std::string read_all(std::FILE* f) {
  std::rewind(f);
  std::string s;
  std::array<char, 4096> buf{};
  while (size_t n = std::fread(buf.data(), 1, buf.size(), f)) s.append(buf.data(), n);
  return s;
}

std::vector<std::string> split_lines(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string line; std::getline(ss, line);) out.push_back(line);
  return out;
}

struct Result {
  int exit_code;
  std::string out, err;
};

// stdout through a pipe, stderr to a file: neither is a terminal, as in a script or CI.
Result exo_sim(const std::string& args, const std::string& name) {
  const std::string err_path = std::string(EXO_BINARY_DIR) + "/" + name + ".stderr";
  const std::string cmd = std::string(EXO_SIM_BINARY) + " " + args + " 2>" + err_path;
  Result r{};
  FILE* pipe = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf{};
  while (size_t n = fread(buf.data(), 1, buf.size(), pipe)) r.out.append(buf.data(), n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream e(err_path);
  std::stringstream ss;
  ss << e.rdbuf();
  r.err = ss.str();
  return r;
}

// "<label>: D/T runs (P %)..." lines; returns them in order.
std::vector<std::string> progress_lines(const std::string& err, const std::string& label) {
  std::vector<std::string> out;
  const std::regex line("^" + label + R"(: \d+/\d+ runs \(\d+ %\).*)");
  for (const auto& l : split_lines(err)) {
    if (std::regex_match(l, line)) out.push_back(l);
  }
  return out;
}

TEST(ProgressReporter, PlainLinesAtMostEveryFivePercent) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  {
    ProgressReporter p("job", 200, "runs", f, ProgressReporter::Style::kLines);
    std::vector<std::thread> workers;
    for (int t = 0; t < 4; ++t) {
      workers.emplace_back([&p] {
        for (int i = 0; i < 50; ++i) p.advance();
      });
    }
    for (auto& w : workers) w.join();
    EXPECT_EQ(p.done(), 200u);
  }
  const auto text = read_all(f);
  std::fclose(f);
  EXPECT_EQ(text.find('\r'), std::string::npos);
  const auto lines = split_lines(text);
  ASSERT_EQ(lines.size(), 21u) << text;  // 0 %, 5 %, ..., 100 %
  EXPECT_EQ(lines.front().rfind("job: 0/200 runs (0 %)", 0), 0u) << lines.front();
  EXPECT_EQ(lines.back().rfind("job: 200/200 runs (100 %)", 0), 0u) << lines.back();
}

TEST(ProgressReporter, FewUnitsGiveALinePerUnitAndAStoppedRunSaysSo) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  {
    ProgressReporter p("job", 3, "runs", f, ProgressReporter::Style::kLines);
    p.advance();
    p.advance();
  }  // destroyed early, as when a run throws
  const auto lines = split_lines(read_all(f));
  std::fclose(f);
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_NE(lines.back().find("2/3 runs"), std::string::npos) << lines.back();
  EXPECT_NE(lines.back().find("stopped"), std::string::npos) << lines.back();
}

TEST(ProgressReporter, TheBarIsRedrawnInPlaceAndEndsWithOneNewline) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  {
    ProgressReporter p("job", 10, "runs", f, ProgressReporter::Style::kBar);
    for (int i = 0; i < 10; ++i) p.advance();
  }
  const auto text = read_all(f);
  std::fclose(f);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << text;
  EXPECT_EQ(text.back(), '\n');
  EXPECT_EQ(std::count(text.begin(), text.end(), '\r'), 12);  // start, 10 units, final
  EXPECT_NE(text.find("100 % 10/10 runs"), std::string::npos) << text;
}

TEST(ExperimentProgress, TableB1KeepsStdoutPureJsonAndReportsOnStderr) {
  const auto r = exo_sim(
      "experiment table-b1 --json --seeds 1 --duration 11 --column fixed_frequency --jobs 2",
      "experiment_progress_b1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto out_lines = split_lines(r.out);
  ASSERT_EQ(out_lines.size(), 1u) << "stdout must be exactly one JSON object:\n" << r.out;
  const auto j = nlohmann::json::parse(r.out);  // throws (fails the test) if not pure JSON
  EXPECT_TRUE(j.contains("rows"));
  const auto lines = progress_lines(r.err, "table-b1");
  // 1 column: 5 runs for the seed (two learners, the frozen actor, two fixed-gain rows) plus
  // 13 + 100 grid runs.
  ASSERT_GE(lines.size(), 3u) << r.err;
  EXPECT_EQ(lines.back().rfind("table-b1: 118/118 runs (100 %)", 0), 0u) << lines.back();
  EXPECT_EQ(r.err.find('\r'), std::string::npos) << "no bar when stderr is not a terminal";
}

TEST(ExperimentProgress, TableC1KeepsStdoutTheMarkdownTable) {
  const auto r = exo_sim("experiment table-c1 --duration 11 --jobs 2", "experiment_progress_c1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.find("table-c1:"), std::string::npos) << "progress leaked into stdout";
  EXPECT_NE(r.out.find("|---"), std::string::npos) << r.out;
  const auto lines = progress_lines(r.err, "table-c1");
  // 3 pilots x 3 environments x (learning run + fixed-gain reference): a line per run.
  ASSERT_EQ(lines.size(), 19u) << r.err;
  EXPECT_EQ(lines.back().rfind("table-c1: 18/18 runs (100 %)", 0), 0u) << lines.back();
}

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
  EXPECT_EQ(lines.back().rfind("table-c1: 36/36 runs (100 %)", 0), 0u) << lines.back();
  int better = 0;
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
        better += learned < fixed ? 1 : 0;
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
      EXPECT_FALSE(row.at("environments").at("flat").at("diverged").get<bool>()) << layout << " " << pilot;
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
  int differ = 0;
  for (const char* pilot : {"A", "B", "C"}) {
    for (const char* env : {"flat", "slope", "stairs"}) {
      const auto& ea = preset.at("pilots").at(pilot).at("environments").at(env);
      const auto& eb = b.at("pilots").at(pilot).at("environments").at(env);
      EXPECT_EQ(ea.at("fixed_gains"), eb.at("fixed_gains")) << pilot << " " << env;
      differ += ea.at("nmse") != eb.at("nmse");
    }
  }
  EXPECT_EQ(differ, 9) << "a learner with another preset learned the same";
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
