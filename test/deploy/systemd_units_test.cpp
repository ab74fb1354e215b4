// The systemd units of the build tree, checked by systemd's own `systemd-analyze verify`.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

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
  EXPECT_EQ(units, 10);  // seven services, the composed chain (exo-chain) and two targets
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
