// The systemd units of the build tree, checked by systemd's own `systemd-analyze verify`.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace fs = std::filesystem;

namespace {

struct Run {
  int code;
  std::string output;
};

Run run(const std::string& command) {
  Run r{};
  FILE* p = popen((command + " 2>&1").c_str(), "r");
  std::array<char, 4096> buf{};
  while (size_t n = fread(buf.data(), 1, buf.size(), p)) r.output.append(buf.data(), n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

const fs::path kUnits = fs::path(EXO_BINARY_DIR) / "systemd";

}  // namespace

TEST(SystemdUnits, EveryServiceAndTargetPassesSystemdAnalyzeVerify) {
  if (run("command -v systemd-analyze").code != 0) GTEST_SKIP() << "systemd-analyze not installed";
  int units = 0;
  for (const auto& entry : fs::directory_iterator(kUnits)) {
    const auto unit = entry.path();
    SCOPED_TRACE(unit.string());
    const auto r = run("cd " + kUnits.string() + " && systemd-analyze verify --man=no " + unit.filename().string());
    EXPECT_EQ(r.code, 0) << r.output;
    EXPECT_EQ(r.output, "") << r.output;
    ++units;
  }
  EXPECT_EQ(units, 11);  // seven services, exo-chain, the Discovery Server and two targets
}

TEST(SystemdUnits, VerifyRejectsABrokenUnit) {
  if (run("command -v systemd-analyze").code != 0) GTEST_SKIP() << "systemd-analyze not installed";
  // The check is real: a unit naming a missing program fails it.
  const fs::path bad = fs::path(EXO_BINARY_DIR) / "exo-broken-test.service";
  std::ofstream(bad) << "[Unit]\nDescription=broken\n[Service]\nType=notify\nExecStart=/nonexistent/exo-nothing\n";
  const auto r = run("systemd-analyze verify --man=no " + bad.string());
  EXPECT_NE(r.code, 0) << r.output;
  fs::remove(bad);
}

TEST(SystemdUnits, ServicesNotifyReadinessAndRunTheirConfig) {
  for (const char* name : {"gateway", "estimator", "gait", "controller", "learner", "monitor", "sim-nodes"}) {
    const auto text = read(kUnits / (std::string("exo-") + name + ".service"));
    SCOPED_TRACE(name);
    EXPECT_NE(text.find("Type=notify"), std::string::npos);
    EXPECT_NE(text.find(std::string("exo-") + name + " --config"), std::string::npos);
    EXPECT_NE(text.find(std::string(name) + ".yaml"), std::string::npos);
    EXPECT_NE(text.find("Restart=on-failure"), std::string::npos);
  }
  EXPECT_NE(read(kUnits / "exo-controller.service").find("WatchdogSec="), std::string::npos);
}

// The real-time chain: each service puts its own 1 kHz threads on SCHED_FIFO (its config says
// rt "auto" -- real time where permitted, else one warning -- and its priority); the unit grants
// exactly that priority and unlimited locked memory to its unprivileged user, and does not make
// the whole process real-time (CPUSchedulingPolicy= would, helpers included). Learner and monitor
// are never real-time (RestrictRealtime=yes).
TEST(SystemdUnits, RealTimeUnitsGrantWhatTheirConfigsAskFor) {
  const std::vector<std::pair<std::string, int>> chain = {
      {"sim-nodes", 80}, {"gateway", 70}, {"estimator", 60}, {"controller", 50}, {"gait", 40}};
  for (const auto& [name, priority] : chain) {
    SCOPED_TRACE(name);
    const auto unit = read(kUnits / ("exo-" + name + ".service"));
    EXPECT_NE(unit.find("LimitRTPRIO=" + std::to_string(priority) + "\n"), std::string::npos);
    EXPECT_NE(unit.find("LimitMEMLOCK=infinity\n"), std::string::npos);
    EXPECT_EQ(unit.find("\nCPUSchedulingPolicy="), std::string::npos);
    const auto config = read(fs::path(EXO_SOURCE_DIR) / "deploy/config" / (name + ".yaml"));
    EXPECT_NE(config.find("rt: \"auto\"\n"), std::string::npos);
    EXPECT_NE(config.find("rt_priority: " + std::to_string(priority) + "\n"), std::string::npos);
  }
  // The composed chain: each component applies its own config; the unit grants the highest.
  const auto composed = read(kUnits / "exo-chain.service");
  EXPECT_NE(composed.find("LimitRTPRIO=70\n"), std::string::npos);
  EXPECT_NE(composed.find("LimitMEMLOCK=infinity\n"), std::string::npos);
  EXPECT_EQ(composed.find("\nCPUSchedulingPolicy="), std::string::npos);
  EXPECT_NE(composed.find("Type=notify"), std::string::npos);
  for (const char* name : {"gateway", "estimator", "gait", "controller"}) {
    SCOPED_TRACE(name);
    EXPECT_NE(composed.find(std::string("-- ") + name + " --config "), std::string::npos);
    EXPECT_NE(composed.find(std::string(name) + ".yaml"), std::string::npos);
  }
  for (const char* name : {"learner", "monitor"}) {
    SCOPED_TRACE(name);
    const auto unit = read(kUnits / (std::string("exo-") + name + ".service"));
    EXPECT_EQ(unit.find("\nCPUSchedulingPolicy="), std::string::npos);
    EXPECT_EQ(unit.find("\nLimitRTPRIO="), std::string::npos);
    EXPECT_NE(unit.find("\nRestrictRealtime=yes\n"), std::string::npos);
  }
}

// Every service runs sandboxed as the one dynamic user of the stack, and no unit's
// `systemd-analyze security` exposure gets worse than the README's table says (all 1.3-1.7 when
// written; 2.5 leaves room for a justified addition, not for dropping the sandbox: without it a
// unit scores 9.6).
TEST(SystemdUnits, EveryServiceIsSandboxedAsTheDynamicUserHualex) {
  for (const auto& entry : fs::directory_iterator(kUnits)) {
    if (entry.path().extension() != ".service") continue;
    SCOPED_TRACE(entry.path().string());
    const auto text = read(entry.path());
    for (const char* line : {"DynamicUser=yes", "User=hualex", "ProtectSystem=strict",
                             "ProtectHome=yes", "NoNewPrivileges=yes", "CapabilityBoundingSet=\n",
                             "PrivateTmp=yes", "StartLimitBurst="}) {
      EXPECT_NE(text.find(std::string("\n") + line), std::string::npos) << line;
    }
    // Our services exit 2 for a bad configuration (not worth a restart); the Discovery Server is
    // Debian's fast-discovery-server.
    if (entry.path().filename() != "exo-discovery.service") {
      EXPECT_NE(text.find("\nRestartPreventExitStatus=2\n"), std::string::npos);
    }
  }
  EXPECT_NE(read(kUnits / "exo-learner.service").find("\nStateDirectory=hualex\n"),
            std::string::npos);
  EXPECT_NE(
      read(kUnits / "exo-learner.service").find("--checkpoint ${STATE_DIRECTORY}/learner.ckpt"),
      std::string::npos);
  EXPECT_NE(read(kUnits / "exo-monitor.service").find("\nLogsDirectory=hualex\n"),
            std::string::npos);
  EXPECT_NE(read(kUnits / "exo-monitor.service").find("--out ${LOGS_DIRECTORY}/monitor"),
            std::string::npos);
}

TEST(SystemdUnits, ExposureScoresStayLow) {
  if (run("systemd-analyze security --help | grep -q -- --offline").code != 0) {
    GTEST_SKIP() << "this systemd-analyze has no security --offline (systemd >= 250 needed)";
  }
  int units = 0;
  for (const auto& entry : fs::directory_iterator(kUnits)) {
    if (entry.path().extension() != ".service") continue;
    SCOPED_TRACE(entry.path().string());
    const auto r =
        run("systemd-analyze security --offline=yes --no-pager " + entry.path().string());
    const auto at = r.output.find("Overall exposure level for ");
    ASSERT_NE(at, std::string::npos) << r.output;
    const auto colon = r.output.find(": ", at);
    const double score = std::stod(r.output.substr(colon + 2));
    std::printf("%s: exposure %.1f\n", entry.path().filename().c_str(), score);
    EXPECT_LE(score, 2.5) << r.output;
    ++units;
  }
  EXPECT_EQ(units, 9);
}
