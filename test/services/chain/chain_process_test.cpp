// exo-chain as a process and deploy/exo-demo --composed: a bad component name exits 2 with one
// clear line, a failing component stops the container with its exit code and is named, SIGTERM
// stops all four components with exit 0, and the composed demo produces commands and a summary
// like the separate one. Domains 165-167 (+ EXO_TEST_DOMAIN_BASE - 100): next to the cluster
// tests' 160-164, apart from the unit tests' 100-159 and from a user's demo (200+).
#include <signal.h>
#include <sys/wait.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "support/child_process.hpp"
#include "support/time_scale.hpp"

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

const std::string kRoot = EXO_SOURCE_DIR;
const std::string kBuild = EXO_BINARY_DIR;
const std::string kChain = EXO_CHAIN_EXE;

std::uint32_t domain_for(int index) {
  const char* base = std::getenv("EXO_TEST_DOMAIN_BASE");
  return static_cast<std::uint32_t>((base ? std::atoi(base) : 100) + 65 + index);
}

std::string slurp(const fs::path& path) { return exo::test::read_text(path.string()); }

// exo-chain as a child process, stdout/stderr into files under <build>/test-output/chain.
class Chain {
 public:
  Chain(const std::string& name, const std::vector<std::string>& arguments) {
    const fs::path dir = fs::path(kBuild) / "test-output/chain";
    fs::create_directories(dir);
    stdout_path_ = (dir / (name + ".stdout")).string();
    stderr_path_ = (dir / (name + ".stderr")).string();
    setenv("EXO_QOS_FILE", (kRoot + "/deploy/qos/exo_qos.xml").c_str(), 1);
    try {
      pid_ = exo::test::spawn_child(kChain, arguments, stdout_path_, stderr_path_);
    } catch (const std::runtime_error&) {
      pid_ = -1;
    }
  }
  ~Chain() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  // The exit status, or -1 (killed by a signal) / -2 (still running after the timeout).
  int wait(std::chrono::milliseconds timeout) {
    const std::optional<int> status = exo::test::wait_child(pid_, timeout);
    if (!status) return -2;
    pid_ = -1;
    return WIFEXITED(*status) ? WEXITSTATUS(*status) : -1;
  }
  bool wait_for_log(const std::string& text, std::chrono::milliseconds timeout) {
    const auto give_up = std::chrono::steady_clock::now() + exo::test::scaled(timeout);
    while (std::chrono::steady_clock::now() < give_up) {
      if (stderr_text().find(text) != std::string::npos) return true;
      std::this_thread::sleep_for(50ms);
    }
    return false;
  }
  void terminate() { kill(pid_, SIGTERM); }
  std::string stdout_text() const { return slurp(stdout_path_); }
  std::string stderr_text() const { return slurp(stderr_path_); }

 private:
  pid_t pid_ = -1;
  std::string stdout_path_, stderr_path_;
};

std::vector<std::string> dds_arguments(std::uint32_t domain) {
  return {"--domain",         std::to_string(domain),
          "--topic-prefix",   "chaintest",
          "--qos-file",       kRoot + "/deploy/qos/exo_qos.xml",
          "--notify-systemd", "false"};
}

// -- NAME <dds arguments> extra...
void add_component(std::vector<std::string>& args, const std::string& name, std::uint32_t domain,
                   const std::vector<std::string>& extra) {
  args.push_back("--");
  args.push_back(name);
  for (const auto& a : dds_arguments(domain)) args.push_back(a);
  args.insert(args.end(), extra.begin(), extra.end());
}

TEST(ChainProcess, BadArgumentsExitTwoWithOneClearLine) {
  {
    Chain chain("bad_name", {"--", "gateway", "--", "gatway", "--joints", "4"});
    EXPECT_EQ(chain.wait(10s), 2);
    EXPECT_EQ(chain.stderr_text(),
              "exo-chain: unknown component 'gatway' (known: gateway, estimator, gait, controller) "
              "(try exo-chain --help)\n");
  }
  {
    Chain chain("no_component", {});
    EXPECT_EQ(chain.wait(10s), 2);
    EXPECT_NE(chain.stderr_text().find("no component given"), std::string::npos)
        << chain.stderr_text();
  }
  {
    Chain chain("help", {"--help"});
    EXPECT_EQ(chain.wait(10s), 0);
    EXPECT_NE(chain.stdout_text().find("usage: exo-chain"), std::string::npos);
    EXPECT_NE(chain.stdout_text().find("controller  exo-controller"), std::string::npos)
        << chain.stdout_text();
  }
}

// What each component would run with, one YAML document per component, in the schema its
// --config reads; a bad option of one of them is its own error and exit 2. Nothing starts.
TEST(ChainProcess, PrintConfigPrintsEveryComponentsEffectiveConfiguration) {
  {
    Chain chain("print_config", {"--print-config", "--", "gateway", "--joints", "4", "--domain",
                                 "7", "--", "controller", "--plant", "hualex", "--domain", "7"});
    EXPECT_EQ(chain.wait(10s), 0) << chain.stderr_text();
    const std::string out = chain.stdout_text();
    const auto gateway = out.find("# component gateway (exo-gateway)\n");
    const auto separator = out.find("\n---\n# component controller (exo-controller)\n");
    ASSERT_EQ(gateway, 0U) << out;
    ASSERT_NE(separator, std::string::npos) << out;
    const std::string first = out.substr(0, separator), second = out.substr(separator);
    EXPECT_NE(first.find("\njoints: 4\n"), std::string::npos) << first;
    EXPECT_NE(first.find("\ndomain: 7\n"), std::string::npos) << first;
    EXPECT_NE(second.find("\nplant: \"hualex\"\n"), std::string::npos) << second;
    EXPECT_NE(second.find("\ndomain: 7\n"), std::string::npos) << second;
    EXPECT_EQ(chain.stderr_text().find("starting"), std::string::npos) << chain.stderr_text();
  }
  {
    Chain chain("print_config_bad", {"--print-config", "--", "gateway", "--joints", "7"});
    EXPECT_EQ(chain.wait(10s), 2);
    EXPECT_NE(chain.stderr_text().find("exo-gateway: --joints: 7 not in {1,4}"), std::string::npos)
        << chain.stderr_text();
  }
}

TEST(ChainProcess, AFailingComponentStopsTheContainerWithItsExitCode) {
  const std::uint32_t domain = domain_for(2);
  std::vector<std::string> args;
  add_component(args, "estimator", domain, {"--joints", "4"});
  add_component(args, "gait", domain, {"--joints", "7"});  // a configuration error: exit 2
  Chain chain("failing_component", args);
  EXPECT_EQ(chain.wait(20s), 2) << chain.stderr_text();
  const std::string log = chain.stderr_text();
  EXPECT_NE(
      log.find("component gait (exo-gait) failed with exit code 2 (bad configuration or command "
               "line): stopping the others"),
      std::string::npos)
      << log;
  EXPECT_NE(log.find("exo-gait: --joints: 7 not in {1,4}"), std::string::npos) << log;
  EXPECT_NE(log.find("component estimator stopped (exit 0)"), std::string::npos) << log;
}

TEST(ChainProcess, SigtermStopsEveryComponentWithExitZero) {
  const std::uint32_t domain = domain_for(1);
  std::vector<std::string> args{"--log-level", "info"};
  add_component(
      args, "gateway", domain,
      {"--joints", "4", "--can-bus", "udp://239.0.0.1:" + std::to_string(47000 + domain)});
  add_component(args, "estimator", domain, {"--joints", "4"});
  add_component(args, "gait", domain, {"--joints", "4"});
  add_component(args, "controller", domain, {"--plant", "hualex"});
  Chain chain("sigterm", args);
  ASSERT_TRUE(chain.wait_for_log("all 4 components ready", 30s)) << chain.stderr_text();
  chain.terminate();
  EXPECT_EQ(chain.wait(20s), 0) << chain.stderr_text();
  const std::string log = chain.stderr_text();
  EXPECT_NE(log.find("stop requested: stopping 4 components"), std::string::npos) << log;
  for (const char* name : {"gateway", "estimator", "gait", "controller"}) {
    EXPECT_NE(log.find(std::string("component ") + name + " stopped (exit 0)"), std::string::npos)
        << name << "\n"
        << log;
  }
  // Each component logged under its own service name, and ended its own way.
  EXPECT_NE(log.find("service=exo-gateway msg=\"summary frames_received="), std::string::npos)
      << log;
  EXPECT_NE(log.find("service=exo-controller msg=\"stopped:"), std::string::npos) << log;
  EXPECT_NE(log.find("service=exo-estimator msg=\"stopped"), std::string::npos) << log;
  EXPECT_NE(log.find("service=exo-gait msg=\"stopped"), std::string::npos) << log;
  EXPECT_NE(log.find("service=exo-chain msg=\"stopped, exit code 0\""), std::string::npos) << log;
}

TEST(ChainProcess, ComposedDemoRunsTheChainInOneProcess) {
  const std::uint32_t domain = domain_for(0);
  const fs::path out = fs::path(kBuild) / "test-output/chain/demo";
  fs::remove_all(out);
  fs::create_directories(out);
  const std::string cmd = kRoot + "/deploy/exo-demo --build-dir " + kBuild + " --out " +
                          out.string() + " --composed --plant 1dof --duration 3 --domain " +
                          std::to_string(domain) + " > " + (out / "demo.stdout").string() + " 2> " +
                          (out / "demo.stderr").string();
  const int status = std::system(cmd.c_str());
  const std::string chain_log = slurp(out / "logs/exo-chain.log");
  const std::string diagnostics =
      "demo stderr:\n" + slurp(out / "demo.stderr") + "\nexo-chain.log:\n" + chain_log +
      "\nexo-sim-nodes.log:\n" + slurp(out / "logs/exo-sim-nodes.log") +
      (fs::exists(out / "logs/exo-chain.stacks")
           ? "\nexo-chain's threads before the kill:\n" + slurp(out / "logs/exo-chain.stacks")
           : std::string());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << diagnostics;

  std::ifstream in(out / "summary.json");
  const nlohmann::json s = nlohmann::json::parse(in, nullptr, false);
  ASSERT_TRUE(s.is_object() && s.contains("processes")) << diagnostics;
  // Four processes: the chain is one of them; nothing ran the chain's services separately.
  std::vector<std::string> names;
  for (const auto& [name, code] : s["processes"].items()) {
    names.push_back(name);
    EXPECT_EQ(code.get<int>(), 0) << name;
  }
  EXPECT_EQ(names,
            (std::vector<std::string>{"exo-chain", "exo-learner", "exo-monitor", "exo-sim-nodes"}));
  EXPECT_FALSE(fs::exists(out / "logs/exo-gateway.log"));

  // Commands answered the nodes' samples and the gateway measured them, as in a separate run.
  for (const char* topic :
       {"sensor_frame", "joint_state", "joint_command", "sim_truth", "gateway_status"}) {
    ASSERT_TRUE(s["messages_received"].contains(topic)) << topic;
  }
  EXPECT_GT(s["messages_received"]["joint_command"].get<double>(), 1000.0);
  EXPECT_GT(s["messages_received"]["sensor_frame"].get<double>(), 1000.0);
  // The estimator component's input checks reach the monitor (EstimatorStatus from inside the
  // container); the gait component had nothing to classify and published none.
  ASSERT_TRUE(s["estimator"].is_object()) << s.dump();
  EXPECT_GT(s["messages_received"]["estimator_status"].get<double>(), 0.0);
  EXPECT_GT(s["estimator"]["frames_received"].get<double>(), 0.0);  // as of its last 1 s status
  EXPECT_EQ(s["estimator"]["frames_rejected"].get<double>(), 0.0);  // a real gateway's frames
  EXPECT_TRUE(s["gait"].is_null()) << s["gait"].dump();
  ASSERT_TRUE(s.contains("e2e_latency_us")) << s.dump();
  EXPECT_GT(s["e2e_latency_us"]["median"].get<double>(), 0.0);
  ASSERT_TRUE(s.contains("cycles_without_command_percent"));
  EXPECT_LT(s["cycles_without_command_percent"].get<double>(), 50.0);
  std::printf(
      "composed 1-DOF demo: e2e median %.0f us, p99 %.0f us, cycles without command %.2f %%\n",
      s["e2e_latency_us"]["median"].get<double>(), s["e2e_latency_us"]["p99"].get<double>(),
      s["cycles_without_command_percent"].get<double>());

  // The container's log: gait has nothing to classify on the 1-DOF rig and said so; the rest
  // stopped on the demo's SIGTERM.
  EXPECT_NE(chain_log.find("component gait finished by itself (exit 0)"), std::string::npos)
      << chain_log;
  for (const char* name : {"gateway", "estimator", "controller"}) {
    EXPECT_NE(chain_log.find(std::string("component ") + name + " stopped (exit 0)"),
              std::string::npos)
        << name << "\n"
        << chain_log;
  }
}

}  // namespace
