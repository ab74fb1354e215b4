// A skipped GoogleTest case shows as skipped in CTest, never as passed, and never hides a failure
// (test/support/gtest_main.cpp, test/support/exo_ctest.cmake). And every test of the tree has a
// timeout scaled for the tree (exo_test_timeout).
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;

struct CommandResult {
  int code = -1;
  std::string output;  // stdout and stderr
};

CommandResult run(const std::string& command) {
  CommandResult result;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return result;
  char buffer[4096];
  for (size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) result.output.append(buffer, n);
  const int status = pclose(pipe);
  result.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

CommandResult run_probe(const std::string& filter) {
  return run(std::string(EXO_SKIP_PROBE) + " --gtest_filter=" + filter);
}

// "name -> Passed | Skipped | Failed" from ctest's progress lines ("1/4 Test #1: name ... Passed").
std::map<std::string, std::string> ctest_verdicts(const std::string& output) {
  std::map<std::string, std::string> verdicts;
  const std::regex line(R"(Test +#[0-9]+: (\S+) \.+ *(?:\*\*\*)?(Passed|Skipped|Failed|Not Run))");
  for (std::sregex_iterator it(output.begin(), output.end(), line), end; it != end; ++it) {
    verdicts[(*it)[1]] = (*it)[2];
  }
  return verdicts;
}

}  // namespace

TEST(SkipExitCode, PassingCasesExitZero) {
  const auto r = run_probe("Probe.Passes");
  EXPECT_EQ(r.code, 0) << r.output;
}

TEST(SkipExitCode, ASkippedCaseAndNoFailureExitsWithTheSkipCodeAndSaysWhy) {
  const auto r = run_probe("Probe.Passes:Probe.Skips");
  EXPECT_EQ(r.code, EXO_TEST_SKIP_CODE) << r.output;
  EXPECT_NE(r.output.find("exo-test: skipped Probe.Skips: probe tool not installed"), std::string::npos)
      << r.output;
}

TEST(SkipExitCode, AFailureWinsOverASkip) {
  const auto r = run_probe("Probe.Fails:Probe.Skips");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_EQ(r.output.find("exo-test: skipped"), std::string::npos) << r.output;
}

TEST(SkipExitCode, AFilterThatSelectsNoCaseFails) {
  // A SKIPPABLE case that was renamed must not pass as an empty run.
  const auto r = run_probe("Probe.NoSuchCase");
  EXPECT_EQ(r.code, 1) << r.output;
}

// The probe registered by a CTest project through the same exo_register_gtest() as exo_test.
TEST(SkipExitCode, CTestReportsSkipsAsSkippedAndFailuresAsFailed) {
  const fs::path project = fs::temp_directory_path() / ("exo_skip_reporting_" + std::to_string(getpid()));
  fs::remove_all(project);
  fs::create_directories(project);
  const std::string probe = EXO_SKIP_PROBE;
  std::ofstream(project / "CMakeLists.txt")
      << "cmake_minimum_required(VERSION 3.22)\nproject(skip_probe NONE)\nenable_testing()\n"
      << "include(" << EXO_SOURCE_DIR << "/test/support/exo_ctest.cmake)\n"
      << "exo_register_gtest(passes COMMAND " << probe << " --gtest_filter=Probe.Passes)\n"
      << "exo_register_gtest(skips COMMAND " << probe << " --gtest_filter=Probe.Passes:Probe.Skips)\n"
      << "exo_register_gtest(fails_and_skips COMMAND " << probe << " --gtest_filter=Probe.Fails:Probe.Skips)\n"
      << "exo_register_gtest(split COMMAND " << probe << " SKIPPABLE Probe.Skips Probe.Fails)\n";
  const fs::path build = project / "build";
  const auto configure = run(std::string(EXO_CMAKE_COMMAND) + " -S " + project.string() + " -B " +
                             build.string() + " -G Ninja");
  ASSERT_EQ(configure.code, 0) << configure.output;
  const auto ctest = run(std::string(EXO_CTEST_COMMAND) + " --test-dir " + build.string());
  EXPECT_NE(ctest.code, 0) << "two tests fail: " << ctest.output;
  const auto verdicts = ctest_verdicts(ctest.output);
  const std::map<std::string, std::string> expected = {
      {"passes", "Passed"},
      {"skips", "Skipped"},
      {"fails_and_skips", "Failed"},
      {"split", "Passed"},  // its pass stays a pass: the skipping and failing cases run apart
      {"split.Probe.Skips", "Skipped"},
      {"split.Probe.Fails", "Failed"},
  };
  EXPECT_EQ(verdicts, expected) << ctest.output;
  EXPECT_NE(ctest.output.find("The following tests did not run:"), std::string::npos) << ctest.output;
  fs::remove_all(project);
}

// Every GoogleTest binary of this tree has the skip code; none uses SKIP_REGULAR_EXPRESSION
// (which CTest 3.25 lets win over a failing exit code).
TEST(SkipExitCode, EveryTestOfThisBuildTreeHasTheSkipCode) {
  const auto listing = run(std::string(EXO_CTEST_COMMAND) + " --test-dir " + EXO_BINARY_DIR +
                           " --show-only=json-v1");
  ASSERT_EQ(listing.code, 0) << listing.output;
  const auto tests = nlohmann::json::parse(listing.output)["tests"];
  ASSERT_GT(tests.size(), 50U);
  // Not GoogleTest binaries: two builds of the layering probes, which have nothing to skip.
  const std::set<std::string> builds = {"test_layering_common_header_is_visible",
                                        "test_layering_sim_header_is_invisible"};
  for (const auto& test : tests) {
    const std::string name = test["name"];
    bool skip_code = false;
    for (const auto& property : test.value("properties", nlohmann::json::array())) {
      EXPECT_NE(property["name"], "SKIP_REGULAR_EXPRESSION") << name;
      if (property["name"] == "SKIP_RETURN_CODE") skip_code = property["value"] == EXO_TEST_SKIP_CODE;
    }
    EXPECT_TRUE(skip_code || builds.count(name) == 1) << name << " has no SKIP_RETURN_CODE "
                                                      << EXO_TEST_SKIP_CODE;
  }
}

// Every test of this tree got its timeout through exo_test_timeout(): a TIMEOUT, and the tree's
// scale in its environment, so a sanitizer tree's slower runs are not cut off by the plain tree's
// timeouts and a test's waits know the scale.
TEST(TestTimeouts, EveryTestOfThisBuildTreeHasATimeoutScaledForTheTree) {
  const auto listing = run(std::string(EXO_CTEST_COMMAND) + " --test-dir " + EXO_BINARY_DIR +
                           " --show-only=json-v1");
  ASSERT_EQ(listing.code, 0) << listing.output;
  const auto tests = nlohmann::json::parse(listing.output)["tests"];
  ASSERT_GT(tests.size(), 50U);
  const std::string scale = "EXO_TEST_TIME_SCALE=" + std::to_string(EXO_TEST_TIME_SCALE);
  for (const auto& test : tests) {
    const std::string name = test["name"];
    bool timeout = false;
    bool scaled = false;
    for (const auto& property : test.value("properties", nlohmann::json::array())) {
      if (property["name"] == "TIMEOUT") timeout = property["value"].get<double>() > 0;
      if (property["name"] == "ENVIRONMENT") {
        for (const auto& variable : property["value"]) scaled = scaled || variable == scale;
      }
    }
    EXPECT_TRUE(timeout) << name << " has no TIMEOUT";
    EXPECT_TRUE(scaled) << name << " has no " << scale << " (its TIMEOUT not set by exo_test_timeout)";
  }
}
