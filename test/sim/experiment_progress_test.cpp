// Long experiments report progress on stderr only: a bar redrawn in place on a terminal, plain
// lines otherwise; stdout stays exactly the JSON or the markdown table.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "progress_reporter.hpp"
#include "sim/exo_sim_process.hpp"

namespace {

using exo::sim::ProgressReporter;
using exo::sim_test::exo_sim;
using exo::sim_test::progress_lines;
using exo::sim_test::split_lines;

std::string read_all(std::FILE* f) {
  std::rewind(f);
  std::string s;
  std::array<char, 4096> buf{};
  while (size_t n = std::fread(buf.data(), 1, buf.size(), f)) s.append(buf.data(), n);
  return s;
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
  // 3 pilots x 3 environments x (learning run + fixed-gain reference + frozen-actor control) = 27
  // runs: the first line, then one per 5 % (a run is 3.7 %: 20 lines for 27 runs).
  ASSERT_EQ(lines.size(), 21u) << r.err;
  EXPECT_EQ(lines.back().rfind("table-c1: 27/27 runs (100 %)", 0), 0u) << lines.back();
  // The markdown names both comparisons.
  EXPECT_NE(r.out.find("cells better than the fixed gains"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("cells better than the frozen initial actor"), std::string::npos) << r.out;
}

}  // namespace
