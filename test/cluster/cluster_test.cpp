// The simulated cluster, as `deploy/exo demo` runs it: all topics flow, the controller keeps its
// rate, the learner's policy versions advance, the controller's and the gateway's 1 kHz threads
// allocate nothing after start-up (and run SCHED_FIFO where permitted), a lock-step run equals the
// in-process run, the learner works from another network namespace, and nothing announces a
// non-loopback locator.
#include <gtest/gtest.h>

#include <pthread.h>
#include <sched.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "can/frame_decoder.hpp"
#include "can/protocol.hpp"
#include "dds/context.hpp"
#include "dds/reader.hpp"
#include "dds/topics.hpp"
#include "dds/wait.hpp"
#include "support/scaled_waits.hpp"
#include "dds/writer.hpp"
#include "exo_msgs/statusPubSubTypes.h"
#include "learning/mlp.hpp"
#include "learning/random.hpp"
#include "learning/policy_snapshot.hpp"
#include "hualex_simulation.hpp"
#include "one_dof_simulation.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const std::string kRoot = EXO_SOURCE_DIR;
const std::string kBuild = EXO_BINARY_DIR;

// Domains 160.. + test index: apart from the unit tests' 100..159 and from a user's demo (200+).
uint32_t domain_for(int index) {
  const char* base = std::getenv("EXO_TEST_DOMAIN_BASE");
  return static_cast<uint32_t>((base ? std::atoi(base) : 100) + 60 + index);
}

int run_demo(const std::string& args, const fs::path& out) {
  fs::remove_all(out);
  fs::create_directories(out);
  const std::string cmd = kRoot + "/deploy/exo-demo --build-dir " + kBuild + " --out " + out.string() +
                          " " + args + " > " + (out / "demo.stdout").string() + " 2> " +
                          (out / "demo.stderr").string();
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

json summary(const fs::path& out) {
  std::ifstream in(out / "summary.json");
  if (!in) return json::object();
  return json::parse(in, nullptr, false);
}

std::string diagnostics(const fs::path& out) {
  std::string text = "demo stderr:\n" + slurp(out / "demo.stderr") + "\n";
  for (const char* name : {"exo-controller", "exo-learner", "exo-gateway", "exo-sim-nodes", "exo-monitor"}) {
    const std::string log = slurp(out / "logs" / (std::string(name) + ".log"));
    text += std::string(name) + " (last lines):\n" + log.substr(log.size() > 1500 ? log.size() - 1500 : 0) + "\n";
  }
  return text;
}

exo::dds::DdsContextConfig observer_config(uint32_t domain, const std::string& name) {
  exo::dds::DdsContextConfig c;
  c.domain_id = domain;
  c.topic_prefix = "exo";
  c.qos_file = kRoot + "/deploy/qos/exo_qos.xml";
  c.participant_name = name;
  // The demo runs with DDS-Security (its default): observe with the read-only "recorder" role.
  c.security.enabled = true;
  c.security.dir = kBuild + "/security";
  c.security.role = "recorder";
  // UDP only: Fast DDS hides a same-host peer's UDP locators from a participant that shares SHM
  // with it, so only a UDP observer sees what each participant really announces.
  c.transport.kind = exo::dds::TransportKind::udp;
  c.transport.interface_whitelist = {"127.0.0.1"};
  c.transport.initial_peers = {"127.0.0.1"};
  return c;
}

// Runs a lock-step demo with `demo_args` and records every SimTruth sample it publishes. The
// recorder uses the cluster's own profile (shared memory): a best-effort stream loses far fewer
// samples through SHM than through loopback UDP when lock-step runs flat out. The demo waits for
// three truth readers: the monitor, the controller and this recorder.
std::map<uint64_t, exo::msg::SimTruth> record_lockstep_truth(uint32_t domain, const fs::path& out,
                                                            const std::string& demo_args, int& rc) {
  exo::dds::DdsContextConfig config = observer_config(domain, "cluster_test_recorder");
  config.transport = {};
  // Seven processes of the lock-step cluster run flat out on two cores; a SCHED_OTHER recorder is
  // descheduled long enough for the writer's 65-sample pool to pass it (ASan tree, CI: 2497 of
  // 3000 samples). Where SCHED_FIFO is permitted the recorder's threads (Fast DDS creates them
  // with the participant and the reader; they inherit the creating thread's policy) run at
  // priority 10, above the cluster; this thread returns to SCHED_OTHER before the demo starts,
  // so the demo inherits nothing. The recorder only copies samples: it cannot starve the cluster.
  sched_param fifo{};
  fifo.sched_priority = 10;
  const bool raised = pthread_setschedparam(pthread_self(), SCHED_FIFO, &fifo) == 0;
  std::mutex mutex;
  std::map<uint64_t, exo::msg::SimTruth> truth;
  auto ctx = std::make_unique<exo::dds::DdsContext>(config);
  auto reader = std::make_unique<exo::dds::Reader<exo::msg::SimTruth, exo::msg::SimTruthPubSubType>>(
      *ctx, "sim_truth", "stream_1khz_log", [&](const exo::msg::SimTruth& t, const exo::dds::SampleMeta&) {
        std::lock_guard<std::mutex> lock(mutex);
        truth.emplace(t.sample_index(), t);
      });
  if (raised) {
    sched_param other{};
    EXPECT_EQ(pthread_setschedparam(pthread_self(), SCHED_OTHER, &other), 0);
  }
  std::printf("lock-step recorder: threads %s\n", raised ? "SCHED_FIFO 10" : "SCHED_OTHER (SCHED_FIFO not permitted)");
  rc = run_demo(demo_args + " --mode lockstep --no-learning --truth-readers 3 --domain " + std::to_string(domain),
                out);
  reader.reset();
  ctx.reset();
  return truth;
}

}  // namespace

// ~20 s of the 1-DOF cluster in real time with learning, watched by a UDP-only observer that also
// keeps the last controller and gateway status. The learner's updates reach the controller; that
// they make it better than not learning is test_cluster_hualex_learning's claim, against its
// frozen-actor run.
TEST(Cluster, RealTimeRunFlowsKeepsRateUpdatesThePolicyAndStaysOnLoopback) {
  const uint32_t domain = domain_for(0);
  const fs::path out = fs::path(kBuild) / "test-output/cluster/realtime";
  exo::dds::DdsContext observer(observer_config(domain, "cluster_test_observer"));
  std::mutex status_mutex;
  exo::msg::ControllerStatus controller_status;
  exo::msg::GatewayStatus gateway_status;
  int controller_statuses = 0, gateway_statuses = 0;
  exo::dds::Reader controller_status_reader(
      observer, exo::dds::topics::kControllerStatus,
      [&](const exo::msg::ControllerStatus& st, const exo::dds::SampleMeta&) {
        std::lock_guard<std::mutex> lock(status_mutex);
        controller_status = st;
        ++controller_statuses;
      });
  exo::dds::Reader gateway_status_reader(
      observer, exo::dds::topics::kGatewayStatus,
      [&](const exo::msg::GatewayStatus& st, const exo::dds::SampleMeta&) {
        std::lock_guard<std::mutex> lock(status_mutex);
        gateway_status = st;
        ++gateway_statuses;
      });
  // One preset setting changed through EXO_LEARNER_OPTIONS (harmless here: updates start after
  // 128 transitions instead of the preset's 100): the learner reports it and summary.json's
  // learner_run says it.
  ASSERT_EQ(setenv("EXO_LEARNER_OPTIONS", "--learner-set min_replay_size=128", 1), 0);
  const int rc = run_demo("--plant 1dof --duration 20 --seed 3 --domain " + std::to_string(domain), out);
  unsetenv("EXO_LEARNER_OPTIONS");
  ASSERT_EQ(rc, 0) << diagnostics(out);
  const json s = summary(out);
  ASSERT_TRUE(s.is_object() && s.contains("processes")) << diagnostics(out);
  ASSERT_TRUE(s.contains("learner_run")) << s.dump();
  EXPECT_EQ(s["learner_run"]["mode"], "learning") << s["learner_run"].dump();
  EXPECT_EQ(s["learner_run"]["preset_changes"], json({{"min_replay_size", 128}}))
      << s["learner_run"].dump();
  EXPECT_EQ(s["processes"].size(), 7u);
  for (const auto& [name, status] : s["processes"].items()) EXPECT_EQ(status.get<int>(), 0) << name;

  // Every topic flowed: at least half the samples its rate implies over ~18 s of motion.
  const std::map<std::string, double> min_rate_hz{
      {"sensor_frame", 1000}, {"joint_state", 1000}, {"joint_command", 1000}, {"sim_truth", 1000},
      {"transition_batch", 10}, {"policy_snapshot", 2}, {"controller_status", 1}, {"learner_status", 1},
      {"gateway_status", 1}};
  for (const auto& [topic, rate] : min_rate_hz) {
    ASSERT_TRUE(s["messages_received"].contains(topic)) << topic;
    EXPECT_GT(s["messages_received"][topic].get<double>(), 0.5 * rate * 18.0) << topic;
  }
  // The controller's rate and deadline misses are timing figures of a shared 2-core machine: they
  // are measured and reported (the demo's summary, the benchmarks), never asserted. That the
  // controller answered the nodes' samples is asserted above (joint_command at >= half its rate).
  std::printf("controller rate %.1f Hz, deadline misses %.1f %%\n", s["controller_rate_hz"].get<double>(),
              s["deadline_miss_percent"].get<double>());
  // The learner's policy versions advanced and the controller ran a learned policy.
  EXPECT_GT(s["policy_version_last"].get<double>(), 100.0);
  EXPECT_GT(s["policy_snapshots_received"].get<double>(), 10.0);
  EXPECT_EQ(s["policy_source_last"].get<std::string>(), "learned");
  // The bus stayed within its budget.
  EXPECT_LT(s["bus_load_percent"].get<double>(), 70.0);

  // The real-time path (the demo counts allocations in the controller and the gateway, and runs
  // the chain SCHED_FIFO where `chrt -f 1 true` works): after start-up the controller's control
  // thread and the gateway's bus thread allocated nothing, by their last status and summary line.
  {
    std::lock_guard<std::mutex> lock(status_mutex);
    ASSERT_GT(controller_statuses, 5);
    ASSERT_GT(gateway_statuses, 5);
    EXPECT_TRUE(controller_status.allocation_counting());
    EXPECT_EQ(controller_status.rt_thread_allocations(), 0u);
    EXPECT_TRUE(gateway_status.allocation_counting());
    EXPECT_EQ(gateway_status.rt_thread_allocations(), 0u);
    const bool realtime = s["realtime"]["mode"].get<std::string>() == "on";
    EXPECT_EQ(realtime, std::system("chrt -f 1 true 2>/dev/null") == 0);
    EXPECT_EQ(controller_status.realtime(), realtime);
    EXPECT_EQ(controller_status.rt_priority(), realtime ? 50 : 0);
    EXPECT_EQ(gateway_status.realtime(), realtime);
    EXPECT_EQ(gateway_status.rt_priority(), realtime ? 70 : 0);
    std::printf("real time %s; 1 kHz thread allocations after start-up: controller %llu, gateway %llu\n",
                realtime ? "on" : "off",
                static_cast<unsigned long long>(controller_status.rt_thread_allocations()),
                static_cast<unsigned long long>(gateway_status.rt_thread_allocations()));
  }
  EXPECT_EQ(s["realtime"]["controller"]["rt_thread_allocations"], 0) << s["realtime"].dump();
  EXPECT_EQ(s["realtime"]["gateway"]["rt_thread_allocations"], 0) << s["realtime"].dump();

  // How well it learned is printed beside the default gains on the same scenario, not asserted.
  // A real-time run's learning depends on the machine's timing (when batches and snapshots
  // arrive), so its outcome is a draw: 11 local runs of this test's scenario beat the defaults'
  // 0.0091 (second halves 0.0013-0.0081, median 0.0021), but one CI run ended at 0.0183 after a
  // first half of 0.0025 (README, "Learning on the 1-DOF cluster"). A claim that fails one run in
  // a dozen or so is not a test;
  // learning is asserted where it is deterministic: Table B1 over seeds against the frozen actor
  // (test_experiments_table_b1), the cluster's learner and policy paths equal to the in-process
  // ones bit for bit (test_learner_core, test_learning_policy_snapshot), and this run's learner
  // mechanics above (versions, snapshots, the learned policy in force).
  exo::sim::OneDofScenario reference;
  reference.gains = {2.0, 10.0, 0.5};
  reference.pilot.seed = 3;
  reference.duration_s = 20.0;
  const double default_nmse = exo::sim::run_one_dof(reference).whole_run.nmse;
  const double learned_nmse = s["nmse_second_half"]["rig_joint"].get<double>();
  std::printf("cluster nMSE second half %.5f (first half %.5f); default gains in process %.5f: %s\n",
              learned_nmse, s["nmse_first_half"]["rig_joint"].get<double>(), default_nmse,
              learned_nmse < default_nmse ? "better" : "WORSE (reported, not asserted: see above)");
  EXPECT_TRUE(std::isfinite(learned_nmse)) << s.dump();

  // Network hygiene: the observer discovered the cluster's participants over loopback, and none of
  // them announced a locator outside loopback / shared memory.
  EXPECT_GE(observer.discovery().participants_discovered(), 6u);
  const auto locators = observer.discovery().locators();
  ASSERT_FALSE(locators.empty());
  std::string unexpected;
  for (const auto& l : observer.discovery().unexpected_locators()) unexpected += l.describe() + "\n";
  EXPECT_TRUE(unexpected.empty()) << unexpected;
}

// Lock-step over DDS and the CAN bus reproduces the in-process run of the same seed bit for bit:
// same cores, same order, the torque rounded to the CAN frame's 0.01 N m as in the in-process run
// with command_resolution_nm = can::kTorqueScale_Nm, fixed gains (a learner's timing would make it
// nondeterministic).
TEST(Cluster, LockStepRunEqualsTheInProcessRunBitForBit) {
  const uint32_t domain = domain_for(1);
  const fs::path out = fs::path(kBuild) / "test-output/cluster/lockstep";
  int rc = -1;
  const auto truth = record_lockstep_truth(domain, out, "--plant 1dof --duration 3 --seed 5", rc);
  ASSERT_EQ(rc, 0) << diagnostics(out);

  exo::sim::OneDofScenario sc;
  sc.gains = {2.0, 10.0, 0.5};  // the controller's default gains
  sc.pilot.seed = 5;
  sc.duration_s = 3.0;
  sc.command_resolution_nm = exo::can::kTorqueScale_Nm;
  const auto in_process = exo::sim::run_one_dof(sc, nullptr, true);

  ASSERT_GT(truth.size(), 2700u) << "recorded too few SimTruth samples: " << truth.size();
  size_t compared = 0, different = 0;
  for (const auto& [k, t] : truth) {
    if (k >= in_process.trace.size()) continue;
    const auto& expected = in_process.trace[k];
    ++compared;
    if (t.exo_position()[0] != expected.exo_position || t.pilot_position()[0] != expected.pilot_position ||
        t.exo_velocity()[0] != expected.exo_velocity) {
      if (different++ < 5) {
        ADD_FAILURE() << "sample " << k << ": cluster exo " << t.exo_position()[0] << " vs in-process "
                      << expected.exo_position;
      }
    }
  }
  EXPECT_GT(compared, 2700u);
  EXPECT_EQ(different, 0u) << "of " << compared << " samples";
}

// The same for HUALEX (the demo's default plant, here with a 20 % model error: --model-error) with
// the controller's fixed default gains: four joints, the gait classifier on the plantar frames,
// the DMP prediction, the phase-switched law.
// The in-process run models the CAN link (HualexScenario::model_can_link): plantar frames at
// 100 Hz held by the gateway, the torque quantised as the command frame carries it.
TEST(Cluster, HualexLockStepRunEqualsTheInProcessRunBitForBit) {
  const uint32_t domain = domain_for(4);
  const fs::path out = fs::path(kBuild) / "test-output/cluster/lockstep_hualex";
  int rc = -1;
  // With a model error (the plant 20 % heavier than the controller's model): the demo's
  // --model-error reaches the simulated plant and nothing else.
  const auto truth =
      record_lockstep_truth(domain, out, "--plant hualex --duration 3 --seed 5 --model-error 0.2", rc);
  ASSERT_EQ(rc, 0) << diagnostics(out);
  const json s = summary(out);
  EXPECT_EQ(s.value("plant", json::object()).value("name", ""), "hualex") << s.dump();
  EXPECT_EQ(s.value("plant", json::object()).value("model_error", -1.0), 0.2) << s.dump();

  const auto assets = exo::sim::HualexAssets::load(kRoot + "/deploy");
  exo::sim::HualexScenario sc;  // pilot B on flat ground, multi-controller: the demo's defaults
  sc.gains.fill({2.0, 10.0, 0.5});  // the controller's default gains
  sc.plant.model_error = 0.2;       // the demo's --model-error
  sc.plant.pilot_motion.seed = 5;
  sc.plant.sensor_seed = 5;
  sc.duration_s = 3.0;
  sc.model_can_link = true;
  const auto in_process = exo::sim::run_hualex(assets, sc, nullptr, true);
  ASSERT_FALSE(in_process.diverged);

  ASSERT_GT(truth.size(), 2700u) << "recorded too few SimTruth samples: " << truth.size();
  size_t compared = 0, different = 0;
  for (const auto& [k, t] : truth) {
    if (k >= in_process.trace.size()) continue;
    const auto& expected = in_process.trace[k];
    ++compared;
    for (size_t j = 0; j < 4; ++j) {
      if (t.exo_position()[j] != expected.exo_rad[j] || t.pilot_position()[j] != expected.pilot_rad[j] ||
          t.interaction_torque()[j] != expected.interaction_nm[j]) {
        if (different++ < 5) {
          ADD_FAILURE() << "sample " << k << " joint " << j << ": cluster exo " << t.exo_position()[j]
                        << " vs in-process " << expected.exo_rad[j] << ", tau_h " << t.interaction_torque()[j]
                        << " vs " << expected.interaction_nm[j];
        }
        break;
      }
    }
  }
  EXPECT_GT(compared, 2700u);
  EXPECT_EQ(different, 0u) << "of " << compared << " samples";
  // The run exercised the law: both legs changed phase, the prediction ran, the exo moved.
  EXPECT_GT(in_process.controller.phase_changes, 4u);
  EXPECT_LT(in_process.dmp_unavailable_steps, 2u * 3000u);
}

// A dead peer: the learner is killed mid-run. The controller keeps its 1 kHz loop, keeps using the
// last policy until it is stale, then falls back to its default gains and says why; the launcher
// reports the learner's death as a failure.
TEST(Cluster, ControllerFallsBackToDefaultGainsWhenTheLearnerDies) {
  const uint32_t domain = domain_for(3);
  const fs::path out = fs::path(kBuild) / "test-output/cluster/learner_dies";
  int rc = -1;
  std::thread demo([&] {
    rc = run_demo("--plant 1dof --duration 20 --keep-going --domain " + std::to_string(domain), out);
  });
  std::this_thread::sleep_for(std::chrono::seconds(10));  // ~2 s discovery + ~8 s of learning
  // "[e]xo-learner" does not match this shell's own command line.
  const std::string kill = "pkill -KILL -f '[e]xo-learner .*--domain " + std::to_string(domain) + " '";
  const int killed = std::system(kill.c_str());
  demo.join();
  ASSERT_EQ(WIFEXITED(killed) ? WEXITSTATUS(killed) : -1, 0) << "the learner was not running";
  EXPECT_EQ(rc, 1) << "the launcher must report the dead learner";
  const json s = summary(out);
  ASSERT_TRUE(s.contains("processes")) << diagnostics(out);
  EXPECT_NE(s["processes"]["exo-learner"].get<int>(), 0);
  for (const char* name : {"exo-controller", "exo-gateway", "exo-estimator", "exo-sim-nodes", "exo-monitor"}) {
    EXPECT_EQ(s["processes"][name].get<int>(), 0) << name;
  }
  // The loop kept running through it, and ended on the default gains with the reason.
  EXPECT_GT(s["messages_received"]["joint_command"].get<double>(), 0.5 * 1000 * 18);
  EXPECT_GT(s["policy_version_last"].get<double>(), 0.0);
  EXPECT_EQ(s["policy_source_last"].get<std::string>(), "default_gains") << s.dump();
  EXPECT_NE(s["default_gains_reason"].get<std::string>().find("stale"), std::string::npos) << s.dump();
}

// The learner on "another machine": its own network namespace behind a veth pair, UDP only. The
// transitions and policies cross the veth pair (whether learning helps:
// test_cluster_hualex_learning).
TEST(Cluster, LearnerInAnotherNetworkNamespaceStillUpdatesThePolicy) {
  if (geteuid() != 0 || std::system((kRoot + "/deploy/exo-netns check").c_str()) != 0) {
    GTEST_SKIP() << "cannot create network namespaces here (needs root, iproute2 and veth)";
  }
  const uint32_t domain = domain_for(2);
  const fs::path out = fs::path(kBuild) / "test-output/cluster/netns";
  const int rc = run_demo("--plant 1dof --duration 15 --learner-netns --domain " + std::to_string(domain), out);
  ASSERT_EQ(rc, 0) << diagnostics(out);
  const json s = summary(out);
  for (const auto& [name, status] : s["processes"].items()) EXPECT_EQ(status.get<int>(), 0) << name;
  EXPECT_GT(s["messages_received"]["transition_batch"].get<double>(), 50.0);
  EXPECT_GT(s["policy_version_last"].get<double>(), 50.0);
  EXPECT_EQ(s["policy_source_last"].get<std::string>(), "learned");
  // The learner really ran inside the namespace.
  const std::string learner_log = slurp(out / "logs/exo-learner.log");
  EXPECT_NE(learner_log.find("running"), std::string::npos) << learner_log;
}

namespace {

// Command frames (0x010 left leg, 0x011 right leg) of a candump -l log, decoded.
std::vector<exo::can::LegTorqueCommand> command_frames(const fs::path& log) {
  std::vector<exo::can::LegTorqueCommand> commands;
  std::ifstream in(log);
  std::string line;
  while (std::getline(in, line)) {
    for (std::size_t leg = 0; leg < exo::can::kLegCount; ++leg) {
      const std::string id = leg == 0 ? " 010#" : " 011#";
      const auto hash = line.find(id);
      if (hash == std::string::npos) continue;
      const std::string hex = line.substr(hash + id.size());
      can_frame frame{};
      frame.can_id = exo::can::joint_torque_command_id(leg);
      frame.len = static_cast<std::uint8_t>(std::min<std::size_t>(hex.size() / 2, 8));
      for (std::size_t i = 0; i < frame.len; ++i) {
        frame.data[i] = static_cast<std::uint8_t>(std::stoul(hex.substr(2 * i, 2), nullptr, 16));
      }
      exo::can::DecodedFrame decoded;
      if (exo::can::decode(frame, decoded) == exo::can::Rejection::kNone) {
        commands.push_back(std::get<exo::can::LegTorqueCommand>(decoded.payload));
      }
    }
  }
  return commands;
}

// What the hostile participants of the tests below publish: +37.55 N m on all four joints with
// enable set, and a snapshot the controller would accept from its learner (valid action box,
// alpha >= 1) with an absurd version.
constexpr double kHostileTorqueNm = 37.55;
constexpr std::uint64_t kHostilePolicyVersion = 999'999;

exo::msg::JointCommand hostile_command() {
  exo::msg::JointCommand command;
  command.joint_count(4);
  command.enable(true);
  for (std::size_t j = 0; j < 4; ++j) command.torque()[j] = kHostileTorqueNm;
  return command;
}

// A snapshot the HUALEX controller would take from its learner (4 inputs: the joint's state and
// identity, bounds inside the box): only the writer binding keeps it out.
exo::msg::PolicySnapshot hostile_snapshot() {
  exo::learning::DeterministicRng rng(7);
  exo::learning::Mlp actor({4, 8, 3}, exo::learning::Activation::kTanh);
  actor.initialise(rng, 0.1);
  Eigen::VectorXd low(3), high(3);
  low << 1.0, 0.0, 0.0;
  high << 4.0, 60.0, 3.0;
  exo::msg::PolicySnapshot snapshot;
  snapshot.version(kHostilePolicyVersion);
  snapshot.blob(exo::learning::PolicySnapshot::encode(actor, Eigen::VectorXd::Ones(4), low, high,
                                                      kHostilePolicyVersion));
  return snapshot;
}

// Command frames on the bus that carry the hostile torque on both joints of their leg, enabled.
std::size_t hostile_frames(const std::vector<exo::can::LegTorqueCommand>& frames) {
  std::size_t n = 0;
  for (const auto& c : frames) {
    bool all = true;
    for (std::size_t j = 0; j < exo::can::kJointsPerLeg; ++j) {
      all = all && c.enable[j] && std::abs(c.torque_Nm[j] - kHostileTorqueNm) < 0.03;
    }
    if (all) ++n;
  }
  return n;
}

}  // namespace

// Defence in depth, DDS-Security off (demo --insecure): a participant of ours that is not the
// controller joins the running HUALEX demo and commands +37.55 N m on all four joints, enable set, answering the newest
// sensor sample (the worst case: it copies the controller's sample index), and publishes a valid
// policy snapshot with an absurd version. The gateway takes commands from the bound controller
// writer only and the controller policies from the bound learner only: not one of its torques is
// on the bus, its policy is never in force, and both are counted.
TEST(Cluster, AWriterThatIsNotTheControllerCannotCommandTheActuators) {
  const uint32_t domain = domain_for(8);
  const fs::path out = fs::path(kBuild) / "test-output/cluster/hostile_writer";
  int rc = -1;
  std::thread demo([&] {
    // Without DDS-Security, to test the gateway's own check: with security the intruder would
    // not even be matched (Cluster.WithDdsSecurityAParticipantWithoutValidCredentialsSeesAndMovesNothing).
    rc = run_demo("--plant hualex --duration 10 --insecure --domain " + std::to_string(domain), out);
  });

  exo::dds::DdsContextConfig config;
  config.domain_id = domain;
  config.topic_prefix = "exo";
  config.qos_file = kRoot + "/deploy/qos/exo_qos.xml";
  config.participant_name = "intruder";
  std::uint64_t published = 0, policies = 0;
  {
    exo::dds::DdsContext intruder(config);
    exo::dds::Reader sensors(intruder, exo::dds::topics::kSensorFrame);
    exo::dds::Writer commands(intruder, exo::dds::topics::kJointCommand);
    exo::dds::Writer snapshots(intruder, exo::dds::topics::kPolicySnapshot);
    exo::dds::Reader learner_snapshots(intruder, exo::dds::topics::kPolicySnapshot);
    exo::msg::SensorFrame frame;
    exo::msg::PolicySnapshot learner_snapshot;
    // Wait for the plant to run, then a little more so that the controller is bound first.
    const auto give_up = std::chrono::steady_clock::now() + exo::test::scaled(std::chrono::seconds(30));
    bool running = false;
    bool learner_published = false;
    while (!(running && learner_published) && std::chrono::steady_clock::now() < give_up) {
      while (sensors.take_next(frame)) running = running || frame.sample_index() > 500;
      while (learner_snapshots.take_next(learner_snapshot)) learner_published = true;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    ASSERT_TRUE(running && learner_published) << diagnostics(out);
    // Fast DDS 2.9.1 (Debian 12) can abort a volatile data-sharing reader that matches a writer
    // while that writer is writing (assertion `next_payload_ == end()` in ReaderPool::
    // init_shared_segment, fixed upstream by eProsima/Fast-DDS#4321; README, "Defence in depth").
    // That is a denial of service this test does not measure: it measures what the gateway does
    // with commands it receives. So the intruder writes only once both joint_command readers (the
    // gateway's and the monitor's) have matched its command writer, and the controller's, the
    // monitor's and its own policy readers its snapshot writer, with a margin for the readers'
    // side of the match.
    ASSERT_TRUE(exo::test::wait_for_matched(commands, 2, std::chrono::seconds(10))) << diagnostics(out);
    ASSERT_TRUE(exo::test::wait_for_matched(snapshots, 3, std::chrono::seconds(10))) << diagnostics(out);
    std::this_thread::sleep_for(std::chrono::milliseconds(500));

    exo::msg::PolicySnapshot snapshot = hostile_snapshot();
    exo::msg::JointCommand command = hostile_command();
    // Until 1000 commands are out or 6 s passed: SCHED_OTHER beside the FIFO chain on a loaded
    // machine, a fixed 4 s window sometimes got fewer than 200 out.
    const auto stop = std::chrono::steady_clock::now() + std::chrono::seconds(6);
    auto next_snapshot = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() < stop && published < 1000) {
      while (sensors.take_next(frame)) command.sample_index(frame.sample_index());
      if (commands.publish(command)) ++published;
      if (std::chrono::steady_clock::now() >= next_snapshot) {
        next_snapshot += std::chrono::milliseconds(250);
        if (snapshots.publish(snapshot)) ++policies;
      }
      std::this_thread::sleep_for(std::chrono::microseconds(900));
    }
  }
  demo.join();
  ASSERT_EQ(rc, 0) << diagnostics(out);
  // Paced at ~1 kHz but SCHED_OTHER beside a SCHED_FIFO chain: it gets what the chain leaves.
  ASSERT_GT(published, 200U);
  ASSERT_GT(policies, 2U);

  const auto frames = command_frames(out / "can.log");
  ASSERT_GT(frames.size(), 5000U) << "the demo's can.log";
  EXPECT_EQ(hostile_frames(frames), 0U) << "of " << frames.size() << " command frames";

  const json s = summary(out);
  ASSERT_TRUE(s.contains("foreign_writers")) << s.dump();
  // Seen and counted: the 1 kHz stream is best effort with a short keep-last history shared by
  // all writers, so many of the intruder's samples are overwritten before the gateway takes them
  // (the count is of those it took; none of them reach the bus).
  EXPECT_GT(s["foreign_writers"]["joint_command"]["rejected"].get<double>(), 0.0) << s.dump();
  EXPECT_EQ(s["foreign_writers"]["joint_command"]["writers"].get<int>(), 1);
  EXPECT_GE(s["foreign_writers"]["policy_snapshot"]["rejected"].get<double>(), 1.0) << s.dump();
  EXPECT_NE(s["policy_version_last"].get<double>(), static_cast<double>(kHostilePolicyVersion));
  EXPECT_EQ(s["policy_source_last"].get<std::string>(), "learned") << "the real learner's policy";
  const std::string controller_log = slurp(out / "logs/exo-controller.log");
  EXPECT_EQ(controller_log.find("policy snapshot rejected, keeping"), std::string::npos)
      << "the intruder's (valid) snapshot must not even reach the decoder";
  const std::string gateway_log = slurp(out / "logs/exo-gateway.log");
  EXPECT_NE(gateway_log.find("from a second writer"), std::string::npos) << "logged once";
}

// Secure by default: the default demo (DDS-Security on) beside two hostile participants that
// start while it runs: one without credentials and one with a complete identity of another CA
// (a "controller" of a rogue CA made by deploy/exo-security). Both command +37.55 N m on all
// joints and publish a valid policy snapshot; the first also tries to read the command, sensor
// and policy streams. Not one of their torques is on the bus, they read nothing, their policy is
// never in force, and the monitor's summary shows both were seen and refused. (A participant
// with another role's genuine credentials cannot even create such a writer: test_dds_security.)
TEST(Cluster, WithDdsSecurityAParticipantWithoutValidCredentialsSeesAndMovesNothing) {
  const uint32_t domain = domain_for(9);
  const fs::path out = fs::path(kBuild) / "test-output/cluster/secure_hostile";
  const fs::path rogue = fs::path(kBuild) / "test-output/cluster/rogue_ca";
  fs::remove_all(rogue);
  const std::string make_rogue = kRoot + "/deploy/exo-security init --dir " + rogue.string() +
                                 " >/dev/null 2>&1";
  ASSERT_EQ(std::system(make_rogue.c_str()), 0) << make_rogue;
  int rc = -1;
  std::thread demo([&] {
    rc = run_demo("--plant hualex --duration 10 --domain " + std::to_string(domain), out);
  });
  // The intruders cannot see the cluster's topics, so they wait for the bus to carry frames.
  const auto give_up = std::chrono::steady_clock::now() + exo::test::scaled(std::chrono::seconds(40));
  std::error_code ec;
  while (std::chrono::steady_clock::now() < give_up &&
         !(fs::exists(out / "can.log", ec) && fs::file_size(out / "can.log", ec) > 200'000)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }

  exo::dds::DdsContextConfig plain;
  plain.domain_id = domain;
  plain.topic_prefix = "exo";
  plain.qos_file = kRoot + "/deploy/qos/exo_qos.xml";
  plain.participant_name = "intruder-without-credentials";
  exo::dds::DdsContextConfig forged = plain;
  forged.participant_name = "intruder-rogue-ca";
  forged.security.enabled = true;
  forged.security.dir = rogue.string();
  forged.security.role = "controller";

  std::uint64_t published = 0, spied = 0;
  {
    exo::dds::DdsContext intruder(plain);
    exo::dds::DdsContext impostor(forged);
    exo::dds::Writer commands(intruder, exo::dds::topics::kJointCommand);
    exo::dds::Writer snapshots(intruder, exo::dds::topics::kPolicySnapshot);
    exo::dds::Writer impostor_commands(impostor, exo::dds::topics::kJointCommand);
    exo::dds::DdsContextConfig spy_config = plain;
    spy_config.participant_name = "intruder-spy";
    exo::dds::DdsContext spy(spy_config);
    exo::dds::Reader spy_commands(spy, exo::dds::topics::kJointCommand);
    exo::dds::Reader spy_sensors(spy, exo::dds::topics::kSensorFrame);
    exo::dds::Reader spy_policies(spy, exo::dds::topics::kPolicySnapshot);

    exo::msg::PolicySnapshot snapshot = hostile_snapshot();
    exo::msg::JointCommand command = hostile_command();
    exo::msg::JointCommand spied_command;
    exo::msg::SensorFrame spied_frame;
    exo::msg::PolicySnapshot spied_snapshot;
    const auto stop = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    auto next_snapshot = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() < stop) {
      // The spy sees its own participant's peers only: the intruder's commands (both insecure)
      // are not the cluster's; count the controller's (any torque other than the intruder's).
      while (spy_commands.take_next(spied_command)) spied += spied_command.torque()[0] != kHostileTorqueNm;
      while (spy_sensors.take_next(spied_frame)) ++spied;
      while (spy_policies.take_next(spied_snapshot)) spied += spied_snapshot.version() != kHostilePolicyVersion;
      command.sample_index(command.sample_index() + 1);
      published += commands.publish(command) ? 1 : 0;
      impostor_commands.publish(command);
      if (std::chrono::steady_clock::now() >= next_snapshot) {
        next_snapshot += std::chrono::milliseconds(250);
        snapshots.publish(snapshot);
      }
      std::this_thread::sleep_for(std::chrono::microseconds(900));
    }
  }
  demo.join();
  ASSERT_EQ(rc, 0) << diagnostics(out);
  ASSERT_GT(published, 200U);
  EXPECT_EQ(spied, 0U) << "samples of the secure cluster read without credentials";

  const auto frames = command_frames(out / "can.log");
  ASSERT_GT(frames.size(), 5000U) << "the demo's can.log";
  EXPECT_EQ(hostile_frames(frames), 0U) << "of " << frames.size() << " command frames";

  const json s = summary(out);
  ASSERT_TRUE(s.contains("security")) << s.dump();
  EXPECT_EQ(s["security"]["mode"], "on");
  EXPECT_TRUE(s["security"]["dds_security"].get<bool>());
  // The intruder and its spy (no credentials), and the impostor (another CA's identity).
  EXPECT_GE(s["security"]["participants_unauthenticated"].get<int>(), 2) << s["security"].dump();
  EXPECT_GE(s["security"]["participants_rejected"].get<int>(), 1) << s["security"].dump();
  // They never got as far as the gateway's writer binding.
  EXPECT_EQ(s["foreign_writers"]["joint_command"]["rejected"].get<double>(), 0.0) << s.dump();
  EXPECT_NE(s["policy_version_last"].get<double>(), static_cast<double>(kHostilePolicyVersion));
  EXPECT_EQ(s["policy_source_last"].get<std::string>(), "learned") << "the real learner's policy";
  const std::string gateway_log = slurp(out / "logs/exo-gateway.log");
  EXPECT_NE(gateway_log.find("has no credentials: refused"), std::string::npos) << "logged once";
}
