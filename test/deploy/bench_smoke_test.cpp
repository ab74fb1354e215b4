// `deploy/exo bench` cannot rot silently: its quick path without the demos (micro-benchmarks at
// a tiny minimum time, 2 s simulations, 2 s DDS ping-pong per transport) runs and writes a
// well-formed bench.json with every figure and bench.md with its tables. Timings are not
// asserted; only that the figures that can always be measured are numbers.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

namespace fs = std::filesystem;

namespace {

std::string read_file(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class BenchSmoke : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    out_ = fs::path(EXO_BINARY_DIR) / "test-output/bench_smoke";
    fs::remove_all(out_);
    const std::string cmd = std::string(EXO_SOURCE_DIR) +
                            "/deploy/exo-bench --quick --no-demo --build-dir " + EXO_BINARY_DIR +
                            " --out " + out_.string() + " >" +
                            (out_ / "../bench_smoke.log").string() + " 2>&1";
    fs::create_directories(out_);
    const int status = std::system(cmd.c_str());
    exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    log_ = read_file(out_ / "../bench_smoke.log");
  }
  static fs::path out_;
  static int exit_code_;
  static std::string log_;
};
fs::path BenchSmoke::out_;
int BenchSmoke::exit_code_ = -1;
std::string BenchSmoke::log_;

TEST_F(BenchSmoke, RunsCleanAndWritesWellFormedJson) {
  ASSERT_EQ(exit_code_, 0) << log_;
  const auto j = nlohmann::json::parse(read_file(out_ / "bench.json"));  // throws if malformed
  ASSERT_TRUE(j.contains("machine")) << j.dump(2);
  EXPECT_GE(j["machine"]["nproc"].get<int>(), 1);
  EXPECT_FALSE(j["machine"]["cpu_model"].get<std::string>().empty());
  EXPECT_FALSE(j["machine"]["kernel"].get<std::string>().empty());
  EXPECT_TRUE(j["quick"].get<bool>());
  EXPECT_TRUE(j["failed"].empty()) << j["failed"].dump();

  std::map<std::string, std::set<std::string>> variants;  // id -> variants ("" for none)
  for (const auto& f : j["figures"]) {
    for (const char* key : {"id", "group", "figure", "value", "unit"}) {
      ASSERT_TRUE(f.contains(key)) << key << " missing in " << f.dump();
    }
    EXPECT_FALSE(f["unit"].get<std::string>().empty()) << f.dump();
    EXPECT_TRUE(f["value"].is_null() || f["value"].is_number()) << f.dump();
    variants[f["id"].get<std::string>()].insert(f.value("variant", ""));
    const std::string group = f["group"];
    if (group == "micro" || group == "sim" ||
        (group == "dds" && f["id"].get<std::string>().find("_lost") == std::string::npos)) {
      // Always measurable: a number, and positive.
      ASSERT_TRUE(f["value"].is_number()) << f.dump();
      EXPECT_GT(f["value"].get<double>(), 0.0) << f.dump();
    }
    if (group == "demo") {
      EXPECT_TRUE(f["value"].is_null()) << "skipped with --no-demo: " << f.dump();
    }
  }
  for (const char* id : {"controller_step_hualex",
                         "controller_step_one_dof",
                         "hualex_swing_inverse_dynamics",
                         "hualex_stance_inverse_dynamics",
                         "hualex_stance_rk4_step",
                         "estimator_step",
                         "gait_classifier_step",
                         "actor_forward_pass",
                         "ddpg_update",
                         "sim_speed_one_dof",
                         "sim_speed_one_dof_learning",
                         "sim_speed_hualex_learning",
                         "dds_round_trip_datasharing_median",
                         "dds_round_trip_datasharing_p99",
                         "dds_round_trip_datasharing_p999",
                         "dds_round_trip_datasharing_insecure_median",
                         "dds_round_trip_datasharing_insecure_p99",
                         "dds_round_trip_datasharing_insecure_p999",
                         "dds_round_trip_shm_median",
                         "dds_round_trip_shm_p99",
                         "dds_round_trip_shm_p999",
                         "dds_round_trip_udp_median",
                         "dds_round_trip_udp_p99",
                         "dds_round_trip_udp_p999"}) {
    EXPECT_EQ(variants.count(id), 1u) << id;
  }
  for (const char* id :
       {"demo_e2e_latency_median", "demo_e2e_latency_p99", "demo_e2e_latency_p999",
        "demo_e2e_latency_max", "demo_cycles_without_command", "demo_controller_rate",
        "demo_deadline_misses", "demo_learner_updates_per_second", "demo_cpu_controller",
        "demo_cpu_gateway", "demo_cpu_sim-nodes"}) {
    ASSERT_EQ(variants.count(id), 1u) << id;
    EXPECT_EQ(variants[id], (std::set<std::string>{"rt", "no_rt", "load"})) << id;
  }
}

TEST_F(BenchSmoke, DdsTransportsAreTheOnesNamed) {
  ASSERT_EQ(exit_code_, 0) << log_;
  const auto j = nlohmann::json::parse(read_file(out_ / "bench.json"));
  for (const auto& f : j["figures"]) {
    if (f["group"] != "dds") continue;
    // "verified: ..." inside a private network namespace; "unverified: ..." where none can be
    // made; never a transport other than the one named (the bench then fails).
    const std::string check = f.value("transport_check", "");
    EXPECT_TRUE(check.rfind("verified", 0) == 0 || check.rfind("unverified", 0) == 0) << f.dump();
  }
}

TEST_F(BenchSmoke, WritesTheMarkdownTables) {
  ASSERT_EQ(exit_code_, 0) << log_;
  const std::string md = read_file(out_ / "bench.md");
  EXPECT_NE(md.find("| figure | value | unit |"), std::string::npos) << md;
  EXPECT_NE(md.find("| figure | with RT | without RT | with load | unit |"), std::string::npos)
      << md;
  EXPECT_NE(md.find("DDS round trip, shared memory transport"), std::string::npos) << md;
  EXPECT_NE(md.find("DDS round trip, UDP loopback transport"), std::string::npos) << md;
}

}  // namespace
