// exo-monitor as a child process on a private domain: the test plays a tiny cluster (SimTruth
// with a known tracking error, ControllerStatus, GatewayStatus, a PolicySnapshot), then sends
// SIGTERM and checks the files the monitor leaves behind. Also --help and bad configs.
#include <gtest/gtest.h>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <iterator>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "dds/wait.hpp"
#include "support/scaled_waits.hpp"
#include "dds/writer.hpp"
#include "exo_msgs/learningPubSubTypes.h"
#include "exo_msgs/statusPubSubTypes.h"
#include "service_test_support.hpp"

namespace exo::service_test {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;
constexpr double kPi = 3.141592653589793;

TEST(MonitorService, HelpExitsZero) {
  std::string err;
  EXPECT_EQ(run_to_completion(EXO_MONITOR_EXE, {"--help"}, &err), 0) << err;
}

TEST(MonitorService, BadConfigExitsTwo) {
  std::string err;
  EXPECT_EQ(run_to_completion(EXO_MONITOR_EXE, {"--joints", "3"}, &err), 2);
  EXPECT_NE(err.find("--joints: 3 not in {1,4}"), std::string::npos) << err;
  EXPECT_EQ(run_to_completion(EXO_MONITOR_EXE, {"--out", "/proc/no_such_dir/out"}, &err), 2);
  EXPECT_NE(err.find("/proc/no_such_dir/out"), std::string::npos) << err;
  const std::string config = std::string(EXO_BINARY_DIR) + "/monitor_bad_key.yaml";
  std::ofstream(config) << "joints: 4\nplot_perod_s: 3\n";
  EXPECT_EQ(run_to_completion(EXO_MONITOR_EXE, {"--config", config}, &err), 2);
  EXPECT_NE(err.find("plot_perod_s"), std::string::npos) << err;
  // --http: a bad address or port is refused like any other value, before DDS.
  EXPECT_EQ(run_to_completion(EXO_MONITOR_EXE, {"--http", "localhost:8080"}, &err), 2);
  EXPECT_NE(err.find("'localhost' is not a dotted IPv4 address"), std::string::npos) << err;
  EXPECT_EQ(run_to_completion(EXO_MONITOR_EXE, {"--http", "127.0.0.1:70000"}, &err), 2);
  EXPECT_NE(err.find("the port must be 1..65535"), std::string::npos) << err;
  EXPECT_EQ(run_to_completion(EXO_MONITOR_EXE, {"--http", "127.0.0.1:80x", "--print-config"}, &err), 2);
  EXPECT_NE(err.find("the port must be a number"), std::string::npos) << err;
  const std::string http_config = std::string(EXO_BINARY_DIR) + "/monitor_bad_http.yaml";
  std::ofstream(http_config) << "http: \"1.2.3:80\"\n";
  EXPECT_EQ(run_to_completion(EXO_MONITOR_EXE, {"--config", http_config}, &err), 2);
  EXPECT_NE(err.find("'1.2.3' is not a dotted IPv4 address"), std::string::npos) << err;
  // A port already in use: exit 2, naming it (the page would otherwise be silently absent).
  const int busy = ::socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(busy, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(busy, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
  ASSERT_EQ(::listen(busy, 1), 0);
  socklen_t length = sizeof address;
  ASSERT_EQ(::getsockname(busy, reinterpret_cast<sockaddr*>(&address), &length), 0);
  const std::string port = std::to_string(ntohs(address.sin_port));
  EXPECT_EQ(run_to_completion(EXO_MONITOR_EXE, {"--http", "127.0.0.1:" + port, "--domain", "190"}, &err), 2);
  EXPECT_NE(err.find("cannot listen on 127.0.0.1:" + port), std::string::npos) << err;
  ::close(busy);
}

TEST(MonitorService, HttpIsInHelpAndPrintConfig) {
  std::string err;
  const std::string out = std::string(EXO_BINARY_DIR) + "/monitor_print_config.yaml";
  // run_to_completion keeps no stdout: the printout goes to a file through a shell.
  ASSERT_EQ(std::system((std::string(EXO_MONITOR_EXE) + " --http 127.0.0.1:8080 --print-config > " +
                         out + " 2>&1").c_str()),
            0);
  std::ifstream printed(out);
  const std::string text((std::istreambuf_iterator<char>(printed)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("http: \"127.0.0.1:8080\""), std::string::npos) << text;
  ASSERT_EQ(std::system((std::string(EXO_MONITOR_EXE) + " --help > " + out + " 2>&1").c_str()), 0);
  std::ifstream help(out);
  const std::string help_text((std::istreambuf_iterator<char>(help)), std::istreambuf_iterator<char>());
  EXPECT_NE(help_text.find("--http"), std::string::npos) << help_text;
}

// Our writers matching says nothing about the monitor's readers having matched us (a best-effort
// reader drops samples of writers it has not discovered yet). Probes with ControllerStatus until
// the live line shows it.
bool monitor_listens(ServiceProcess& service,
                     dds::Writer<msg::ControllerStatus, msg::ControllerStatusPubSubType>& controller) {
  msg::ControllerStatus probe;
  probe.policy_source(msg::POLICY_LEARNED);
  probe.policy_version(3);
  probe.loop_period_mean_us(1000.0);
  probe.loop_jitter_us(4.0);
  return exo::test::wait_until(
      [&] {
        controller.publish(probe);
        return service.stdout_text().find("ctrl 1000.0Hz") != std::string::npos;
      },
      10s);
}

// The first match waits for the DDS-Security handshake with the monitor: it stalled beyond 10 s
// in 2 of ~40 runs beside other DDS tests on a loaded machine (2026-12-25; the monitor then logs
// the test's participant, exo-test's identity, as not authenticated after 5 s), never alone. A
// passing run waits only as long as it takes (typically 0.1-1.3 s).
constexpr auto kHandshakeWait = std::chrono::seconds(30);

// A 1-joint exo-monitor writing into <build>/<stem>_<pid>, and this test's participant with the
// writers every case needs.
struct MonitorUnderTest {
  MonitorUnderTest(const std::string& suite, const std::string& stem)
      : out(fresh_directory(stem)),
        service(EXO_MONITOR_EXE, {"--joints", "1", "--out", out.string()}, suite,
                out.string() + "_log"),
        context(context_config(suite, "monitor-test")),
        truth(context, "sim_truth", "stream_1khz"),
        controller(context, "controller_status", "status") {}
  static fs::path fresh_directory(const std::string& stem) {
    const fs::path dir = fs::path(EXO_BINARY_DIR) / (stem + "_" + std::to_string(getpid()));
    fs::remove_all(dir);
    return dir;
  }
  fs::path out;
  ServiceProcess service;
  dds::DdsContext context;
  dds::Writer<msg::SimTruth, msg::SimTruthPubSubType> truth;
  dds::Writer<msg::ControllerStatus, msg::ControllerStatusPubSubType> controller;
};

TEST(MonitorService, WritesSummaryCsvAndPlotsOnSigterm) {
  MonitorUnderTest m("monitor", "monitor_service_out");
  const fs::path& out = m.out;
  ServiceProcess& service = m.service;
  dds::DdsContext& context = m.context;
  auto& truth = m.truth;
  auto& controller = m.controller;
  dds::Writer<msg::GatewayStatus, msg::GatewayStatusPubSubType> gateway(context, "gateway_status",
                                                                        "status");
  dds::Writer<msg::PolicySnapshot, msg::PolicySnapshotPubSubType> policy(context,
                                                                         "policy_snapshot", "policy");
  ASSERT_TRUE(exo::test::wait_for_matched(truth, 1, kHandshakeWait)) << service.stderr_text();
  ASSERT_TRUE(exo::test::wait_for_matched(controller, 1, 10s)) << service.stderr_text();
  ASSERT_TRUE(exo::test::wait_for_matched(gateway, 1, 10s)) << service.stderr_text();
  dds::Writer<msg::EstimatorStatus, msg::EstimatorStatusPubSubType> estimator(
      context, "estimator_status", "status");
  dds::Writer<msg::GaitStatus, msg::GaitStatusPubSubType> gait(context, "gait_status", "status");
  ASSERT_TRUE(exo::test::wait_for_matched(policy, 1, 10s)) << service.stderr_text();
  ASSERT_TRUE(exo::test::wait_for_matched(estimator, 1, 10s)) << service.stderr_text();
  ASSERT_TRUE(exo::test::wait_for_matched(gait, 1, 10s)) << service.stderr_text();

  ASSERT_TRUE(monitor_listens(service, controller)) << service.stderr_text();

  // 2000 samples: pilot a 1 Hz sine of 0.5 rad; exo lags it by 0.05 rad in the first half and
  // 0.01 rad in the second: nMSE = 2 e^2 / a^2 = 0.02 and 0.0008.
  msg::SimTruth sample;
  sample.joint_count(1);
  for (std::uint64_t k = 0; k < 2000; ++k) {
    const double pilot = 0.5 * std::sin(2 * kPi * 0.001 * static_cast<double>(k));
    sample.pilot_position()[0] = pilot;
    sample.exo_position()[0] = pilot - (k < 1000 ? 0.05 : 0.01);
    sample.interaction_torque()[0] = 2.0;
    sample.sample_index(k);
    truth.publish(sample);
    if (k % 2 == 1) std::this_thread::sleep_for(1ms);
    if (k % 500 == 0) {
      msg::ControllerStatus status;
      status.policy_source(msg::POLICY_LEARNED);
      status.policy_version(3 + k / 500);
      status.loop_period_mean_us(1000.0);
      status.loop_jitter_us(4.0);
      controller.publish(status);
      msg::GatewayStatus bus;
      bus.bus_load_percent(57.0);
      gateway.publish(bus);
      msg::EstimatorStatus e;  // cumulative: the last one is the summary's
      e.frames_received(k + 1);
      e.future_stamps(k / 500 + 1);
      e.last_rejection(msg::SENSOR_FRAME_REJECTION_FUTURE_STAMP);
      e.last_rejection_sample_index(k);
      estimator.publish(e);
      msg::GaitStatus g;
      g.frames_received(k + 1);
      g.plantar_pressure_invalid(2 * (k / 500));
      g.last_rejection(k == 0 ? msg::SENSOR_FRAME_REJECTION_NONE
                              : msg::SENSOR_FRAME_REJECTION_PLANTAR_PRESSURE);
      gait.publish(g);
    }
  }
  msg::PolicySnapshot snapshot;
  snapshot.version(42);
  snapshot.blob(std::vector<std::uint8_t>(100, 7));
  policy.publish(snapshot);
  std::this_thread::sleep_for(1500ms);  // at least one live line and the snapshot delivered

  ASSERT_EQ(service.terminate_and_wait(15s), 0) << service.stderr_text();
  const std::string live = service.stdout_text();
  EXPECT_NE(live.find("ctrl 1000.0Hz jit 4.0us"), std::string::npos) << live;
  EXPECT_NE(live.find("nMSE rig "), std::string::npos) << live;
  EXPECT_NE(live.find("policy v6 learned bus 57%"), std::string::npos) << live;

  for (const char* file : {"summary.json", "tracking.csv", "status.csv", "tracking.png",
                           "interaction_torque.png", "learner.png", "timing.png", "cycle_rms.png",
                           "gains.png", "tracking_zoom.png"}) {
    EXPECT_TRUE(fs::exists(out / file)) << file;
  }
  std::ifstream in(out / "summary.json");
  ASSERT_TRUE(in.good());
  const auto summary = nlohmann::json::parse(in);
  // Best effort: how many samples a loaded machine drops varies, but every one of the 2000 is
  // accounted for, as received or as lost (from the sequence-number gaps).
  const double lost = summary["messages_lost"]["sim_truth"].get<double>();
  const double received = summary["messages_received"]["sim_truth"].get<double>();
  EXPECT_GT(received, 1000.0);
  // A gap is only seen before a later sample: a lost tail (rare) is the one thing not counted.
  EXPECT_LE(received + lost, 2000.0);
  EXPECT_GE(received + lost, 1950.0);
  // A lost sample removes one term of a constant error: the halves stay exact to rounding as
  // long as the pilot's variance is estimated over nearly a whole period (few % at most).
  EXPECT_NEAR(summary["nmse_first_half"]["rig_joint"].get<double>(), 0.02, 0.02 * 0.05);
  EXPECT_NEAR(summary["nmse_second_half"]["rig_joint"].get<double>(), 0.0008, 0.0008 * 0.05);
  EXPECT_NEAR(summary["rms_interaction_torque_nm"]["rig_joint"].get<double>(), 2.0, 1e-9);
  EXPECT_NEAR(summary["controller_rate_hz"].get<double>(), 1000.0, 1e-9);
  EXPECT_NEAR(summary["bus_load_percent"].get<double>(), 57.0, 1e-9);
  EXPECT_EQ(summary["policy_snapshot_version_last"].get<std::uint64_t>(), 42U);
  EXPECT_EQ(summary["policy_version_last"].get<std::uint64_t>(), 6U);  // the controller's
  EXPECT_GT(summary["duration_s"].get<double>(), 1.0);
  EXPECT_FALSE(summary.contains("processes"));
  // The last of 4 estimator and gait statuses (best effort: one may be lost, never the values of
  // another sample mixed in).
  ASSERT_TRUE(summary["estimator"].is_object()) << summary.dump();
  const auto e_received = summary["estimator"]["frames_received"].get<std::uint64_t>();
  EXPECT_TRUE(e_received == 1 || e_received == 501 || e_received == 1001 || e_received == 1501)
      << e_received;
  EXPECT_EQ(summary["estimator"]["rejected"]["future_stamp"].get<std::uint64_t>(),
            (e_received - 1) / 500 + 1);
  EXPECT_EQ(summary["estimator"]["last_rejection"].get<std::string>(), "future_stamp");
  EXPECT_EQ(summary["estimator"]["last_rejection_sample_index"].get<std::uint64_t>(),
            e_received - 1);
  EXPECT_GT(summary["messages_received"]["estimator_status"].get<double>(), 0.0);
  ASSERT_TRUE(summary["gait"].is_object()) << summary.dump();
  const auto g_received = summary["gait"]["frames_received"].get<std::uint64_t>();
  EXPECT_EQ(summary["gait"]["rejected"]["plantar_pressure"].get<std::uint64_t>(),
            2 * ((g_received - 1) / 500));
  EXPECT_EQ(summary["gait"]["last_rejection"].get<std::string>(),
            g_received == 1 ? "none" : "plantar_pressure");
  fs::remove_all(out);
}


// SIGKILL: no clean-up runs, so what survives is what the monitor flushed. It flushes tracking.csv
// and status.csv once a second: every row up to the last second before the kill is on disk and
// whole (a torn last line is the only partial one), summary.json and the plots are not (they are
// written on SIGTERM).
TEST(MonitorService, AKilledMonitorLeavesItsRowsUpToTheLastSecondOnDisk) {
  MonitorUnderTest m("monitor_kill", "monitor_kill_out");
  const fs::path& out = m.out;
  ServiceProcess& service = m.service;
  auto& truth = m.truth;
  auto& controller = m.controller;
  ASSERT_TRUE(exo::test::wait_for_matched(truth, 1, kHandshakeWait)) << service.stderr_text();
  ASSERT_TRUE(exo::test::wait_for_matched(controller, 1, 10s)) << service.stderr_text();
  ASSERT_TRUE(monitor_listens(service, controller)) << service.stderr_text();

  // ~3.5 s of samples paced at <= 1 kHz, then the kill at once.
  msg::SimTruth sample;
  sample.joint_count(1);
  std::uint64_t k = 0;
  for (const auto stop = std::chrono::steady_clock::now() + 3500ms;
       std::chrono::steady_clock::now() < stop; ++k) {
    const double pilot = 0.5 * std::sin(2 * kPi * 0.001 * static_cast<double>(k));
    sample.pilot_position()[0] = pilot;
    sample.exo_position()[0] = pilot - 0.01;
    sample.sample_index(k);
    truth.publish(sample);
    std::this_thread::sleep_for(1ms);
  }
  const std::uint64_t last_published = k - 1;
  ASSERT_TRUE(service.kill_and_reap());

  EXPECT_FALSE(fs::exists(out / "summary.json"));
  std::ifstream tracking(out / "tracking.csv");
  ASSERT_TRUE(tracking.good());
  std::string header, line;
  ASSERT_TRUE(std::getline(tracking, header));
  const auto columns = std::count(header.begin(), header.end(), ',') + 1;
  std::vector<std::string> rows;
  while (std::getline(tracking, line)) rows.push_back(line);
  ASSERT_GT(rows.size(), 100U) << "about 300 rows of 10 samples were due";
  if (tracking.eof() && !rows.empty() &&
      std::count(rows.back().begin(), rows.back().end(), ',') + 1 != columns) {
    rows.pop_back();  // torn by the kill: the only row allowed to be partial
  }
  std::uint64_t last_recorded = 0;
  for (const auto& row : rows) {
    ASSERT_EQ(std::count(row.begin(), row.end(), ',') + 1, columns) << row;
    const auto first = row.find(',');
    last_recorded = std::max<std::uint64_t>(
        last_recorded, std::stoull(row.substr(first + 1, row.find(',', first + 1) - first - 1)));
  }
  // The flush period (1 s) plus the monitor's 5 ms loop and the delivery: at <= 1 kHz pacing,
  // fewer than 1500 samples.
  EXPECT_GE(last_recorded + 1500, last_published)
      << "last recorded " << last_recorded << ", last published " << last_published;
  std::ifstream status(out / "status.csv");
  std::size_t status_rows = 0;
  while (std::getline(status, line)) ++status_rows;
  EXPECT_GE(status_rows, 1U + 2U) << "the header and at least two of the 1 s rows";
  fs::remove_all(out);
}

}  // namespace
}  // namespace exo::service_test
