// exo-sim-nodes (lock-step, 1-DOF) and exo-gateway as real child processes on a private DDS domain
// and a test-unique UDP CAN group: this test plays the controller, answering every SensorFrame
// with a JointCommand, and checks that samples advance, SimTruth flows, and --record wrote a
// candump log that our reader (and can-utils' log2asc, when installed) parse.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fcntl.h>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "can/candump_log.hpp"
#include "can/protocol.hpp"
#include "dds/context.hpp"
#include "dds/reader.hpp"
#include "dds/writer.hpp"
#include "exo_msgs/jointPubSubTypes.h"
#include "exo_msgs/sensorsPubSubTypes.h"
#include "exo_msgs/statusPubSubTypes.h"
#include "support/time_scale.hpp"

extern char** environ;

namespace {

using namespace std::chrono_literals;

std::string qos_file() { return std::string(EXO_SOURCE_DIR) + "/deploy/qos/exo_qos.xml"; }

// A child process with stderr to a file; killed at the end of the test if still running.
class Child {
 public:
  Child(const std::vector<std::string>& argv, const std::string& stderr_path)
      : stderr_path_(stderr_path) {
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 2, stderr_path.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    if (posix_spawn(&pid_, args[0], &actions, nullptr, args.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
  }
  ~Child() {
    if (pid_ > 0 && !exited_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  bool running() const { return pid_ > 0 && !exited_; }
  // Exit status, or -1 if still running after `timeout`.
  int wait(std::chrono::milliseconds timeout) {
    const auto give_up = std::chrono::steady_clock::now() + exo::test::scaled(timeout);
    while (!exited_) {
      int status = 0;
      const pid_t r = waitpid(pid_, &status, WNOHANG);
      if (r == pid_) {
        exited_ = true;
        code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        break;
      }
      if (std::chrono::steady_clock::now() >= give_up) return -1;
      std::this_thread::sleep_for(10ms);
    }
    return code_;
  }
  bool poll_exited() { return wait(0ms) != -1; }
  void terminate() {
    if (running()) kill(pid_, SIGTERM);
  }
  std::string log() const {
    std::ifstream in(stderr_path_);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
  bool exited_ = false;
  int code_ = -1;
  std::string stderr_path_;
};

int run_and_wait(const std::vector<std::string>& argv, const std::string& stderr_path) {
  Child child(argv, stderr_path);
  return child.wait(20s);
}

// Runs both processes with this test as the controller; `lockstep` picks the nodes' mode.
void run_cluster(bool lockstep) {
  const int pid = static_cast<int>(getpid()) + (lockstep ? 0 : 1);
  const std::uint32_t domain = 100 + static_cast<std::uint32_t>(pid % 60);  // 100..159: README, "Tests"
  const std::string prefix = "test" + std::to_string(pid) + "_gw";
  const std::string bus = "udp://239.255." + std::to_string((pid >> 8) & 0xFF) + "." +
                          std::to_string(pid & 0xFF) + ":" + std::to_string(40000 + pid % 20000);
  const std::string dir = EXO_BINARY_DIR;
  const std::string record = dir + "/gateway_cluster_" + std::to_string(pid) + ".log";
  const std::vector<std::string> common = {"--domain", std::to_string(domain), "--topic-prefix",
                                           prefix, "--qos-file", qos_file(), "--can-bus", bus};

  exo::dds::DdsContextConfig config;
  config.domain_id = domain;
  config.topic_prefix = prefix;
  config.qos_file = qos_file();
  config.participant_name = "gateway-cluster-test";
  // The processes run with DDS-Security (their default); this test plays their peers.
  config.security.enabled = true;
  config.security.dir = dir + "/security";
  config.security.role = "test";
  exo::dds::DdsContext context(config);
  exo::dds::Reader<exo::msg::SensorFrame, exo::msg::SensorFramePubSubType> sensors(
      context, "sensor_frame", "stream_1khz");
  // stream_1khz_log: 64 deep, so samples are not overwritten between two polls of this loop.
  exo::dds::Reader<exo::msg::SimTruth, exo::msg::SimTruthPubSubType> truths(context, "sim_truth",
                                                                           "stream_1khz_log");
  exo::dds::Reader<exo::msg::GatewayStatus, exo::msg::GatewayStatusPubSubType> statuses(
      context, "gateway_status", "status");
  exo::dds::Writer<exo::msg::JointCommand, exo::msg::JointCommandPubSubType> commands(
      context, "joint_command", "stream_1khz");

  // Lock-step: a slow answer must neither trip the watchdogs nor step the nodes with
  // enable=false frames, so the timeouts are long. Real time: the defaults.
  std::vector<std::string> gateway_args = {EXO_GATEWAY_BINARY, "--joints", "1", "--record",
                                           record, "--status-period-ms", "200"};
  if (lockstep) {
    gateway_args.insert(gateway_args.end(),
                        {"--node-timeout-ms", "1000", "--command-timeout-ms", "5000"});
  }
  gateway_args.insert(gateway_args.end(), common.begin(), common.end());
  Child gateway(gateway_args, dir + "/gateway_cluster_gateway_" + (lockstep ? "lockstep" : "realtime") + ".stderr");
  ASSERT_TRUE(gateway.running());
  // Lock-step: exactly 600 steps. Real time: 1.5 s of 1 kHz ticks, of which the first are booting.
  const int kSteps = 600;
  // Real time: the nodes run for this long by the clock. A sanitizer tree steps several times
  // slower (and beside other tests), so it gets its time scale's worth of seconds for the same
  // asserted number of steps (> 500).
  const std::string realtime_duration = std::to_string(1.5 * exo::test::time_scale());
  std::vector<std::string> node_args = {EXO_SIM_NODES_BINARY, "--mode",
                                        lockstep ? "lockstep" : "realtime", "--plant", "1dof",
                                        "--duration", lockstep ? std::string("0.6") : realtime_duration,
                                        // this test reads sim_truth: lock-step waits for it
                                        "--truth-readers", lockstep ? "1" : "0"};
  node_args.insert(node_args.end(), common.begin(), common.end());
  Child nodes(node_args, dir + "/gateway_cluster_nodes_" + (lockstep ? "lockstep" : "realtime") + ".stderr");
  ASSERT_TRUE(nodes.running());

  // Be the controller: one command per new SensorFrame (re-sent if a frame went missing).
  exo::msg::SensorFrame frame;
  exo::msg::JointCommand command;
  exo::msg::SimTruth truth;
  exo::msg::GatewayStatus status;
  command.joint_count(1);
  command.enable(true);
  std::vector<std::uint64_t> indices;
  std::set<std::uint64_t> truth_indices;
  std::uint64_t statuses_seen = 0;
  auto last_answer = std::chrono::steady_clock::now();
  const auto give_up = std::chrono::steady_clock::now() + exo::test::scaled(20s);
  bool answered_any = false;
  while (std::chrono::steady_clock::now() < give_up && !nodes.poll_exited()) {
    bool fresh = false;
    while (sensors.take_next(frame)) {
      indices.push_back(frame.sample_index());
      fresh = true;
    }
    while (truths.take_next(truth)) truth_indices.insert(truth.sample_index());
    while (statuses.take_next(status)) ++statuses_seen;
    const bool stalled = answered_any && std::chrono::steady_clock::now() - last_answer > 50ms;
    if (fresh || (lockstep && stalled)) {
      // A small restoring torque from the raw 19-bit ticks (ticks near 2^19 are negative angles).
      const std::int32_t ticks = frame.encoder_ticks()[0];
      const double angle = (ticks > 262144 ? ticks - 524288 : ticks) * (6.283185307179586 / 524288);
      command.torque()[0] = -5.0 * angle;
      command.sample_index(frame.sample_index());
      commands.publish(command);
      answered_any = true;
      last_answer = std::chrono::steady_clock::now();
    }
    std::this_thread::sleep_for(100us);
  }
  const int nodes_exit = nodes.wait(5s);
  EXPECT_EQ(nodes_exit, 0) << nodes.log();
  // Let the gateway's last status out, then stop it like systemd would.
  std::this_thread::sleep_for(300ms);
  while (statuses.take_next(status)) ++statuses_seen;
  gateway.terminate();
  EXPECT_EQ(gateway.wait(10s), 0) << gateway.log();

  ASSERT_FALSE(indices.empty()) << "no SensorFrame arrived\n" << gateway.log() << nodes.log();
  EXPECT_EQ(indices.front(), 0U) << "the first samples are the booting ones";
  for (std::size_t i = 1; i < indices.size(); ++i) {
    ASSERT_GE(indices[i], indices[i - 1]) << "sample_index went backwards at " << i;
    if (indices[i - 1] > 0) {
      ASSERT_GT(indices[i], indices[i - 1]) << "repeated index at " << i;
    }
  }
  if (lockstep) {
    EXPECT_EQ(indices.back(), static_cast<std::uint64_t>(kSteps)) << nodes.log();
    // Best effort on loopback may lose a few, not most.
    EXPECT_GT(indices.size(), static_cast<std::size_t>(kSteps * 9 / 10));
    // SimTruth is not waited for (KEEP_LAST 1, best effort): a newer one may replace an unread
    // one while this thread sleeps, so expect most of them and the end of the run.
    EXPECT_GT(truth_indices.size(), static_cast<std::size_t>(kSteps / 2));
    EXPECT_GE(*truth_indices.rbegin(), static_cast<std::uint64_t>(kSteps - 10));
    EXPECT_LE(*truth_indices.rbegin(), static_cast<std::uint64_t>(kSteps));
    EXPECT_NE(nodes.log().find("summary mode=lockstep steps=600"), std::string::npos)
        << nodes.log();
  } else {
    // 1.5 s (times the tree's time scale) at 1 kHz minus discovery and boot: the nodes' clock
    // advanced for at least a third of the plain tree's 1.5 s. No timing claims beyond that
    // (shared CI machine).
    EXPECT_GT(indices.back(), 500U) << nodes.log();
    EXPECT_GT(truth_indices.size(), 500U);
  }
  EXPECT_GE(statuses_seen, 1U);
  EXPECT_EQ(status.frames_rejected(), 0U);
  EXPECT_GT(status.frames_received(), static_cast<std::uint64_t>(kSteps));
  EXPECT_GE(status.frames_sent(), static_cast<std::uint64_t>(kSteps) / 2);

  // The recording: every line parses; feedback and command frames are in it.
  exo::can::CandumpLogReader reader(record);
  exo::can::CandumpRecord line;
  std::size_t feedback = 0, command_frames = 0, total = 0;
  while (reader.next(line)) {
    ++total;
    ASSERT_TRUE(line.timestamp.has_value());
    EXPECT_EQ(line.interface, "can0");
    const canid_t id = line.frame.can_id & CAN_SFF_MASK;
    feedback += id == exo::can::joint_feedback_id(0);
    command_frames += exo::can::is_joint_torque_command_id(id);
  }
  EXPECT_GE(feedback, static_cast<std::size_t>(kSteps));
  // Two frames (one per leg) per command.
  EXPECT_GE(command_frames, static_cast<std::size_t>(lockstep ? 2 * kSteps : kSteps));
  EXPECT_GT(total, feedback + command_frames) << "plantar, IMU and heartbeat frames too";

  const bool have_log2asc = access("/usr/bin/log2asc", X_OK) == 0;
  if (have_log2asc) {
    const std::string asc = record + ".asc";
    const int code = run_and_wait({"/usr/bin/log2asc", "-I", record, "-O", asc, "can0"},
                                  dir + "/gateway_cluster_log2asc.stderr");
    EXPECT_EQ(code, 0);
    std::ifstream in(asc);
    std::size_t asc_lines = 0;
    for (std::string text; std::getline(in, text);) asc_lines += text.find(" 20 ") != std::string::npos;
    EXPECT_GE(asc_lines, static_cast<std::size_t>(kSteps)) << "log2asc did not convert the frames";
    std::remove(asc.c_str());
  }
  std::remove(record.c_str());
  // Everything else was checked above; what is missing shows as a skip, not as a pass.
  if (!have_log2asc) GTEST_SKIP() << "log2asc (can-utils) not installed: the recording's conversion was not checked";
}

TEST(GatewayCluster, LockstepSampleFlowAndRecording) { run_cluster(true); }

TEST(GatewayCluster, RealtimeSampleFlow) { run_cluster(false); }

TEST(GatewayCluster, BadConfigurationExitsWithTwoAndHelpWithZero) {
  const std::string dir = EXO_BINARY_DIR;
  const std::string err = dir + "/gateway_cluster_config.stderr";
  EXPECT_EQ(run_and_wait({EXO_GATEWAY_BINARY, "--joints", "3"}, err), 2);
  EXPECT_EQ(run_and_wait({EXO_GATEWAY_BINARY, "--can-bus", "tcp://x"}, err), 2);
  EXPECT_EQ(run_and_wait({EXO_GATEWAY_BINARY, "--help"}, err), 0);
  EXPECT_EQ(run_and_wait({EXO_SIM_NODES_BINARY, "--mode", "fast"}, err), 2);
  EXPECT_EQ(run_and_wait({EXO_SIM_NODES_BINARY, "--model-error", "2"}, err), 2);
  EXPECT_EQ(run_and_wait({EXO_SIM_NODES_BINARY, "--help"}, err), 0);
  const std::string yaml = dir + "/gateway_cluster_bad.yaml";
  std::ofstream(yaml) << "joints: 4\nnode_timeout: 5\n";  // typo of node_timeout_ms
  EXPECT_EQ(run_and_wait({EXO_GATEWAY_BINARY, "--config", yaml}, err), 2);
  std::ifstream in(err);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("node_timeout"), std::string::npos) << text;
  std::remove(yaml.c_str());
}

}  // namespace
