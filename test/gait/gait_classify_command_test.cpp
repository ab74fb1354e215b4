#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "gait_classify_command.hpp"
#include "synthetic_gait_traces.hpp"

namespace exo::sim {
namespace {

using exo::test::GaitTraceSpec;
using exo::test::make_gait_trace;
using exo::test::PlantarSignal;
using exo::test::SyntheticGaitTrace;

struct CommandResult {
  int exit_code;
  std::string out;
  std::string err;
};

CommandResult run_command(std::vector<std::string> arguments) {
  arguments.insert(arguments.begin(), "gait-classify");
  std::vector<char*> argv;
  for (auto& argument : arguments) argv.push_back(argument.data());
  argv.push_back(nullptr);
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  const int code = gait_classify_command(static_cast<int>(arguments.size()), argv.data());
  const std::string out = testing::internal::GetCapturedStdout();
  const std::string err = testing::internal::GetCapturedStderr();
  return {code, out, err};
}

std::string temp_path(const std::string& name) { return testing::TempDir() + "gait_cmd_" + name; }

void write_file(const std::string& path, const std::string& text) {
  std::ofstream file(path);
  file << text;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream stream(text);
  std::string line;
  while (std::getline(stream, line)) lines.push_back(line);
  return lines;
}

// Writes the trace as CSV with the given load column names (force plate: one per foot; insole:
// heel and toe per foot, left first).
std::string write_trace(const SyntheticGaitTrace& trace, const std::string& name,
                        const std::vector<std::string>& columns) {
  const std::string path = temp_path(name);
  std::ofstream file(path);
  file << "# recorded-style synthetic trace\ntime";
  for (const auto& column : columns) file << ',' << column;
  file << '\n';
  char time[32];
  for (std::size_t k = 0; k < trace.time_s.size(); ++k) {
    std::snprintf(time, sizeof time, "%.3f", trace.time_s[k]);
    file << time;
    for (std::size_t c = 0; c < trace.cells_per_foot; ++c)
      file << ',' << trace.pressures[k].left[c];
    for (std::size_t c = 0; c < trace.cells_per_foot; ++c) {
      file << ',' << trace.pressures[k].right[c];
    }
    file << '\n';
  }
  return path;
}

// Fraction of rows after 3 s whose phases match the truth; checks the row format on the way.
double agreement(const SyntheticGaitTrace& trace, const std::string& output) {
  const auto lines = lines_of(output);
  EXPECT_EQ(lines.size(), trace.time_s.size() + 1);
  if (lines.size() != trace.time_s.size() + 1) return 0.0;
  EXPECT_EQ(lines[0], "time,left_phase,right_phase");
  std::size_t agree = 0, scored = 0;
  char expected_time[32];
  for (std::size_t k = 0; k < trace.time_s.size(); ++k) {
    const std::string& line = lines[k + 1];
    std::snprintf(expected_time, sizeof expected_time, "%.3f", trace.time_s[k]);
    const auto first = line.find(','), second = line.rfind(',');
    EXPECT_EQ(line.substr(0, first), expected_time);
    const std::string left = line.substr(first + 1, second - first - 1);
    const std::string right = line.substr(second + 1);
    for (const auto& word : {left, right}) {
      EXPECT_TRUE(word == "stance" || word == "swing" || word == "unknown") << line;
    }
    if (trace.time_s[k] < 3.0) continue;
    scored += 2;
    agree += (left == "stance") == trace.left_stance[k] && left != "unknown";
    agree += (right == "stance") == trace.right_stance[k] && right != "unknown";
  }
  return static_cast<double>(agree) / static_cast<double>(scored);
}

TEST(GaitClassifyCommand, ClassifiesDefaultLeftRightColumns) {
  GaitTraceSpec spec;
  spec.duration_s = 12.0;
  spec.sample_rate_hz = 200.0;
  const SyntheticGaitTrace trace = make_gait_trace(spec);
  const std::string path = write_trace(trace, "default.csv", {"left", "right"});
  const CommandResult result = run_command({"--input", path});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_EQ(result.err, "");
  EXPECT_GT(agreement(trace, result.out), 0.95);
  EXPECT_NE(lines_of(result.out)[1].find("unknown"), std::string::npos)
      << "the first sample cannot be classified yet";
}

TEST(GaitClassifyCommand, UsesSeveralCellsPerFootByName) {
  GaitTraceSpec spec;
  spec.signal = PlantarSignal::insole_adc_counts;
  spec.duration_s = 12.0;
  spec.sample_rate_hz = 100.0;
  spec.noise = 12.0;
  spec.offset_drift_counts_per_s = 10.0;
  const SyntheticGaitTrace trace = make_gait_trace(spec);
  const std::string path = write_trace(trace, "insole.csv", {"l_heel", "l_toe", "r_heel", "r_toe"});
  const CommandResult result = run_command({"--input", path, "--column", "l_heel", "--column",
                                            "l_toe", "--column", "r_heel", "--column", "r_toe"});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_GT(agreement(trace, result.out), 0.95);
  // Explicit assignment gives the same answer.
  const CommandResult explicit_result =
      run_command({"--input", path, "--left-column", "l_heel", "--left-column", "l_toe",
                   "--right-column", "r_heel", "--right-column", "r_toe"});
  ASSERT_EQ(explicit_result.exit_code, 0) << explicit_result.err;
  EXPECT_EQ(explicit_result.out, result.out);
  // Swapping the feet swaps the output columns: assignment really follows the flags.
  const CommandResult swapped =
      run_command({"--input", path, "--left-column", "r_heel", "--left-column", "r_toe",
                   "--right-column", "l_heel", "--right-column", "l_toe"});
  ASSERT_EQ(swapped.exit_code, 0);
  const auto normal_lines = lines_of(result.out);
  const auto swapped_lines = lines_of(swapped.out);
  const std::string& row = normal_lines[800];
  const auto first = row.find(','), second = row.rfind(',');
  EXPECT_EQ(swapped_lines[800], row.substr(0, first) + "," + row.substr(second + 1) + "," +
                                    row.substr(first + 1, second - first - 1));
}

TEST(GaitClassifyCommand, ReportsErrorsOnOneLineWithExitCode2) {
  const auto expect_error = [](const std::vector<std::string>& arguments,
                               const std::string& fragment) {
    const CommandResult result = run_command(arguments);
    EXPECT_EQ(result.exit_code, 2) << fragment;
    EXPECT_NE(result.err.find(fragment), std::string::npos) << result.err;
    EXPECT_EQ(lines_of(result.err).size(), 1u) << result.err;
    EXPECT_EQ(result.out, "");
  };
  expect_error({"--input", temp_path("does_not_exist.csv")}, "cannot open input file");
  const std::string good = temp_path("good.csv");
  write_file(good, "time,left,right\n0.00,1,2\n0.01,3,4\n");
  expect_error({"--input", good, "--column", "left_heel", "--column", "right"},
               "no column 'left_heel'");
  expect_error({"--input", good, "--column", "pressure"}, "cannot tell which foot");
  expect_error({"--input", good, "--left-column", "left"}, "no column for the right foot");
  expect_error({"--input", good, "--frobnicate"}, "frobnicate");
  expect_error({}, "--input");
  const std::string bad = temp_path("bad.csv");
  write_file(bad, "# comment\ntime,left,right\n0.00,1,2\n0.01,x3,4\n");
  expect_error({"--input", bad}, "bad.csv:4: column 'left': 'x3' is not a number");
  const std::string short_row = temp_path("short.csv");
  write_file(short_row, "time,left,right\n0.00,1,2\n0.01,3\n");
  expect_error({"--input", short_row}, "short.csv:3: expected 3 fields");
  const std::string backwards = temp_path("backwards.csv");
  write_file(backwards, "time,left,right\n0.00,1,2\n0.00,3,4\n");
  expect_error({"--input", backwards}, "backwards.csv:3: time 0.00 s does not increase");
}

}  // namespace
}  // namespace exo::sim
