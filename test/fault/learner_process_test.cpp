// exo-learner as a real process on a private DDS domain (174-177), the test playing the
// controller over DDS (transition_batch out; policy_snapshot and learner_status in):
//   - stopped and started again with --checkpoint, it resumes: policy versions continue;
//   - --fresh starts over from random weights although the checkpoint exists;
//   - a stale temporary file, and a writer SIGKILLed in the middle of a checkpoint write, leave
//     the previous checkpoint valid: the learner resumes from it; the learner itself SIGKILLed
//     at arbitrary moments while it checkpoints every 50 ms always leaves one it resumes from;
//   - bad arguments, preset changes the config cannot take among them: exit 2 with one error
//     line; so is a checkpoint of another state size (domain 232).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <random>
#include <regex>
#include <sstream>
#include <thread>
#include <vector>

#include "checkpoint_file.hpp"
#include "learner_core.hpp"
#include "learning/presets.hpp"
#include "dds/reader.hpp"
#include "dds/topics.hpp"
#include "dds/wait.hpp"
#include "support/scaled_waits.hpp"
#include "dds/writer.hpp"
#include "fault_process.hpp"

namespace exo::fault_test {
namespace {

using namespace std::chrono_literals;
namespace topics = dds::topics;
namespace fs = std::filesystem;

constexpr std::uint32_t kResumeDomain = 174;
constexpr std::uint32_t kCrashDomain = 175;
constexpr std::uint32_t kArgumentsDomain = 176;
constexpr std::uint32_t kStateSizeDomain = 232;

// The controller's side: transition batches at 10 Hz from a thread (valid 1-DOF transitions,
// actions inside the learner's box), and the policy versions the learner publishes.
class ControllerStandIn {
 public:
  ControllerStandIn(std::uint32_t domain, const std::string& suite)
      : context_(context_config(domain, suite, "learner-peers")),
        batch_writer_(context_, topics::kTransitionBatch),
        policy_reader_(context_, topics::kPolicySnapshot, [this](const msg::PolicySnapshot& s, const dds::SampleMeta&) {
          std::lock_guard<std::mutex> lock(mutex_);
          versions_.push_back(s.version());
        }) {}
  ~ControllerStandIn() { stop(); }

  void start() {
    running_ = true;
    thread_ = std::thread([this] {
      std::mt19937 rng(7);
      std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
      msg::TransitionBatch batch;
      while (running_) {
        batch.transitions().clear();
        for (int i = 0; i < 50; ++i) {
          msg::Transition t;
          t.joint(0);
          const float th = 0.3f * unit(rng), thd = 2.0f * unit(rng), thdd = 10.0f * unit(rng);
          t.state({th, thd, thdd});
          t.action({5.5f + 4.0f * unit(rng), 15.0f + 10.0f * unit(rng), 1.5f + unit(rng)});
          t.reward(-th * th);
          t.next_state({th + 0.001f * thd, thd + 0.001f * thdd, thdd});
          batch.transitions().push_back(t);
        }
        batch_writer_.publish(batch);
        std::this_thread::sleep_for(100ms);
      }
    });
  }
  void stop() {
    running_ = false;
    if (thread_.joinable()) thread_.join();
  }
  bool wait_for_learner() {
    return exo::test::wait_for_matched(batch_writer_, 1, 10s) && exo::test::wait_for_matched(policy_reader_, 1, 10s);
  }
  std::vector<std::uint64_t> versions() {
    std::lock_guard<std::mutex> lock(mutex_);
    return versions_;
  }
  void forget() {
    std::lock_guard<std::mutex> lock(mutex_);
    versions_.clear();
  }
  // Waits until a published version satisfies `condition`; returns the versions seen.
  template <class Condition>
  bool wait_for_version(Condition&& condition, std::chrono::milliseconds timeout) {
    return wait_until(
        [&] {
          const auto v = versions();
          return std::any_of(v.begin(), v.end(), condition);
        },
        timeout);
  }

 private:
  dds::DdsContext context_;
  dds::Writer<msg::TransitionBatch, msg::TransitionBatchPubSubType> batch_writer_;
  dds::Reader<msg::PolicySnapshot, msg::PolicySnapshotPubSubType> policy_reader_;
  std::mutex mutex_;
  std::vector<std::uint64_t> versions_;
  std::atomic<bool> running_{false};
  std::thread thread_;
};

std::vector<std::string> learner_arguments(const std::string& checkpoint, double checkpoint_period_s) {
  return {"--plant", "1dof", "--joints", "1", "--checkpoint", checkpoint, "--checkpoint-period-s",
          std::to_string(checkpoint_period_s), "--policy-period-ms", "100", "--status-period-ms", "100",
          "--updates-per-second", "400", "--seed", "3"};
}

std::uint64_t first(const std::vector<std::uint64_t>& v) { return v.empty() ? 0 : v.front(); }
std::uint64_t last(const std::vector<std::uint64_t>& v) { return v.empty() ? 0 : v.back(); }

TEST(LearnerProcess, CheckpointResumeContinuesVersionsAndFreshStartsOver) {
  const std::string out = output_directory("learner_resume");
  const std::string checkpoint = out + "/learner.ckpt";
  ControllerStandIn controller(kResumeDomain, "resume");
  controller.start();

  // Run 1: learns until its policy passed version 400, then stops (SIGTERM: saves the checkpoint).
  std::uint64_t last_run1 = 0;
  {
    ServiceProcess learner(EXO_LEARNER_EXE, learner_arguments(checkpoint, 60), kResumeDomain, "resume", out + "/run1");
    ASSERT_TRUE(controller.wait_for_learner()) << learner.stderr_text();
    ASSERT_TRUE(controller.wait_for_version([](std::uint64_t v) { return v >= 400; }, 30s)) << learner.stderr_text();
    EXPECT_EQ(learner.signal_and_wait(SIGTERM, 10s), 0) << learner.stderr_text();
    EXPECT_NE(learner.stderr_text().find("checkpoint saved"), std::string::npos) << learner.stderr_text();
    last_run1 = last(controller.versions());
  }
  ASSERT_TRUE(fs::exists(checkpoint));
  EXPECT_FALSE(fs::exists(learner::checkpoint_temp_path(checkpoint)));
  controller.forget();

  // Run 2, same command line: resumes; its first policy is newer than every policy of run 1.
  std::uint64_t first_run2 = 0;
  std::uint64_t resumed_updates = 0;
  {
    ServiceProcess learner(EXO_LEARNER_EXE, learner_arguments(checkpoint, 60), kResumeDomain, "resume", out + "/run2");
    ASSERT_TRUE(controller.wait_for_version([](std::uint64_t) { return true; }, 30s)) << learner.stderr_text();
    EXPECT_EQ(learner.signal_and_wait(SIGTERM, 10s), 0) << learner.stderr_text();
    const std::string log = learner.stderr_text();
    std::smatch resumed;
    ASSERT_TRUE(std::regex_search(log, resumed, std::regex("resumed from checkpoint [^:]+: ([0-9]+) updates"))) << log;
    resumed_updates = std::stoull(resumed[1]);
    first_run2 = first(controller.versions());
  }
  std::printf("run 1 published up to policy v%llu and saved %llu updates; run 2 (resumed) started at v%llu\n",
              static_cast<unsigned long long>(last_run1), static_cast<unsigned long long>(resumed_updates),
              static_cast<unsigned long long>(first_run2));
  EXPECT_GE(resumed_updates, last_run1) << "the checkpoint holds at least what run 1 published";
  EXPECT_GT(first_run2, resumed_updates) << "policy versions continue from the checkpoint";
  controller.forget();

  // Run 3, --fresh: random weights again, versions start over.
  std::vector<std::string> fresh = learner_arguments(checkpoint, 60);
  fresh.push_back("--fresh");
  {
    ServiceProcess learner(EXO_LEARNER_EXE, fresh, kResumeDomain, "resume", out + "/run3");
    ASSERT_TRUE(controller.wait_for_version([](std::uint64_t) { return true; }, 30s)) << learner.stderr_text();
    EXPECT_EQ(learner.signal_and_wait(SIGTERM, 10s), 0) << learner.stderr_text();
    EXPECT_EQ(learner.stderr_text().find("resumed from checkpoint"), std::string::npos) << learner.stderr_text();
  }
  const std::uint64_t first_run3 = first(controller.versions());
  std::printf("run 3 (--fresh) started at v%llu\n", static_cast<unsigned long long>(first_run3));
  EXPECT_LT(first_run3, last_run1) << "--fresh must not continue from the checkpoint";
  controller.stop();
}

TEST(LearnerProcess, ACrashMidWriteLeavesACheckpointItResumesFrom) {
  const std::string out = output_directory("learner_crash");
  const std::string checkpoint = out + "/learner.ckpt";
  ControllerStandIn controller(kCrashDomain, "crash");
  controller.start();
  // A real checkpoint to begin with.
  {
    ServiceProcess learner(EXO_LEARNER_EXE, learner_arguments(checkpoint, 60), kCrashDomain, "crash", out + "/seed");
    ASSERT_TRUE(controller.wait_for_learner()) << learner.stderr_text();
    ASSERT_TRUE(controller.wait_for_version([](std::uint64_t v) { return v >= 100; }, 30s)) << learner.stderr_text();
    EXPECT_EQ(learner.signal_and_wait(SIGTERM, 10s), 0) << learner.stderr_text();
  }
  const std::vector<std::uint8_t> saved = learner::read_checkpoint(checkpoint);
  const std::uint64_t last_seed = last(controller.versions());

  // A writer SIGKILLed half-way through replacing it (the learner's own write function, in a
  // child process of this test; deterministic: the kill comes from inside the write).
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    learner::write_checkpoint_atomic(checkpoint, std::vector<std::uint8_t>(saved.size(), 0xEE), [] { raise(SIGKILL); });
    _exit(0);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
  ASSERT_TRUE(fs::exists(learner::checkpoint_temp_path(checkpoint))) << "the crash left its half-written file";
  EXPECT_EQ(learner::read_checkpoint(checkpoint), saved);

  // The learner resumes from the previous checkpoint, and its own next write replaces the
  // leftover (checkpoint every 0.2 s).
  controller.forget();
  {
    ServiceProcess learner(EXO_LEARNER_EXE, learner_arguments(checkpoint, 0.2), kCrashDomain, "crash", out + "/resume");
    ASSERT_TRUE(controller.wait_for_version([](std::uint64_t) { return true; }, 30s)) << learner.stderr_text();
    std::this_thread::sleep_for(500ms);
    EXPECT_EQ(learner.signal_and_wait(SIGTERM, 10s), 0) << learner.stderr_text();
    EXPECT_NE(learner.stderr_text().find("resumed from checkpoint"), std::string::npos) << learner.stderr_text();
  }
  // (Checked once it stopped: while it runs, a write of its own may be under way.)
  EXPECT_FALSE(fs::exists(learner::checkpoint_temp_path(checkpoint)));
  EXPECT_NE(learner::read_checkpoint(checkpoint), saved) << "it wrote checkpoints of its own";
  EXPECT_GT(first(controller.versions()), last_seed);

  // The learner itself SIGKILLed while it checkpoints every 50 ms, at moments that do not line up
  // with its writes: each time, the next start resumes (an unusable checkpoint would be exit 1).
  // Not a deterministic mid-write kill -- the fork above is -- but the same invariant on the real
  // process.
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> delay_ms(300, 900);
  int kills = 0;
  for (int trial = 0; trial < 3; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    controller.forget();
    ServiceProcess learner(EXO_LEARNER_EXE, learner_arguments(checkpoint, 0.05), kCrashDomain, "crash",
                           out + "/kill" + std::to_string(trial));
    ASSERT_TRUE(controller.wait_for_version([](std::uint64_t) { return true; }, 30s)) << learner.stderr_text();
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms(rng)));
    ASSERT_EQ(learner.signal_and_wait(SIGKILL, 10s), -SIGKILL);
    ASSERT_NE(learner.stderr_text().find("resumed from checkpoint"), std::string::npos) << learner.stderr_text();
    ++kills;
  }
  EXPECT_EQ(kills, 3);
  // And after the last kill too.
  std::string err;
  std::vector<std::string> args = learner_arguments(checkpoint, 60);
  controller.forget();
  {
    ServiceProcess learner(EXO_LEARNER_EXE, args, kCrashDomain, "crash", out + "/final");
    ASSERT_TRUE(controller.wait_for_version([](std::uint64_t) { return true; }, 30s)) << learner.stderr_text();
    EXPECT_EQ(learner.signal_and_wait(SIGTERM, 10s), 0) << learner.stderr_text();
    EXPECT_NE(learner.stderr_text().find("resumed from checkpoint"), std::string::npos) << learner.stderr_text();
  }
  controller.stop();
}

TEST(LearnerProcess, BadArgumentsExitTwoWithOneLine) {
  const std::string out = output_directory("learner_arguments");
  const std::vector<std::string> base = {"--domain", std::to_string(kArgumentsDomain), "--qos-file", qos_file(),
                                         "--notify-systemd", "false", "--rt", "off"};
  const std::vector<std::vector<std::string>> cases = {
      {"--joints", "9"},          {"--plant", "3dof"},       {"--policy-period-ms", "1"},
      {"--checkpoint-period-s", "0"}, {"--fresh", "--no-such-option"}, {"--seed", "-4"},
      {"--config", "/nonexistent/learner.yaml"},
  };
  for (const auto& bad : cases) {
    std::vector<std::string> args = base;
    args.insert(args.end(), bad.begin(), bad.end());
    std::string err;
    SCOPED_TRACE(bad[0] + " " + bad[1]);
    EXPECT_EQ(run_to_completion(EXO_LEARNER_EXE, args, &err), 2) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  }
  // Preset changes the config cannot take (learning::apply_ddpg_setting validates each key): exit
  // 2 with one error line naming the setting and the reason, and nothing else: the learner's
  // configuration is checked before the node starts (no real-time line, no DDS participant).
  const std::vector<std::array<std::string, 3>> bad_presets = {
      {"--actor-learning-rate", "0",
       "learner setting 'actor_learning_rate=0': DdpgConfig: learning rates must be positive"},
      {"--p-max", "0", "learner setting 'p_max=0'"},
      {"--discount", "1", "learner setting 'discount=1': DdpgConfig: discount must be in [0, 1)"},
      {"--learner-set", "actor_update_interval=0",
       "learner setting 'actor_update_interval=0': DdpgConfig: actor_update_interval must be >= 1"},
      {"--learner-set", "p_maximum=5", "learner setting 'p_maximum=5': unknown field 'p_maximum'"},
      {"--learner-set", "target_mix", "learner setting 'target_mix': expected FIELD=VALUE"},
  };
  for (const auto& [key, value, reason] : bad_presets) {
    std::vector<std::string> args = base;
    args.insert(args.end(), {key, value});
    std::string err;
    SCOPED_TRACE(key + " " + value);
    EXPECT_EQ(run_to_completion(EXO_LEARNER_EXE, args, &err), 2) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    EXPECT_NE(err.find("level=error"), std::string::npos) << err;
    EXPECT_NE(err.find(reason), std::string::npos) << err;
  }
  // An unusable checkpoint is a runtime failure (1), said in one error line, and --fresh runs
  // past it: the check is real.
  const std::string garbage = out + "/garbage.ckpt";
  std::FILE* f = std::fopen(garbage.c_str(), "wb");
  ASSERT_NE(f, nullptr);
  std::fputs("not a checkpoint", f);
  std::fclose(f);
  std::vector<std::string> args = base;
  args.insert(args.end(), {"--checkpoint", garbage});
  std::string err;
  EXPECT_EQ(run_to_completion(EXO_LEARNER_EXE, args, &err), 1) << err;
  EXPECT_NE(err.find("unusable"), std::string::npos) << err;
}

// A checkpoint of another state size than the learner builds -- a 3-state HUALEX one written
// before HUALEX's learner saw the joint's identity, a 4-state one given to the rig's learner -- is
// refused at start, never reinterpreted: exit 2 (a configuration error; systemd's
// RestartPreventExitStatus=2 does not restart it), one error line naming the file, both sizes and
// --fresh, and the file is left as it was. --fresh runs past it and replaces it on stop.
TEST(LearnerProcess, ACheckpointOfAnotherStateSizeIsRefusedWithExitTwo) {
  const std::string out = output_directory("learner_state_size");
  const std::string shared = out + "/hualex_shared.ckpt";
  const std::string identity = out + "/hualex_joint_identity.ckpt";
  using learning::HualexLearnerState;
  learner::write_checkpoint_atomic(
      shared, learner::LearnerCore(learning::hualex_ddpg_config(3, HualexLearnerState::kShared), 4).checkpoint());
  learner::write_checkpoint_atomic(
      identity, learner::LearnerCore(learning::hualex_ddpg_config(3, HualexLearnerState::kJointIdentity), 4,
                                     learning::hualex_joint_features())
                    .checkpoint());
  const std::vector<std::uint8_t> shared_bytes = learner::read_checkpoint(shared);

  struct Case {
    std::string plant, joints, checkpoint, stored, built;
  };
  const std::vector<Case> cases = {
      {"hualex", "4", shared, "3 states (theta, theta', theta'')",
       "4 states (theta, theta', theta'' and the joint's identity)"},
      {"1dof", "1", identity, "4 states (theta, theta', theta'' and the joint's identity)",
       "3 states (theta, theta', theta'')"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.plant);
    std::string err;
    EXPECT_EQ(run_to_completion(EXO_LEARNER_EXE,
                                {"--plant", c.plant, "--joints", c.joints, "--checkpoint", c.checkpoint, "--domain",
                                 std::to_string(kStateSizeDomain), "--qos-file", qos_file(), "--notify-systemd",
                                 "false", "--rt", "off"},
                                &err),
              2)
        << err;
    // One error line says it all (the real-time line before it is the runtime's, at info).
    std::vector<std::string> errors;
    std::istringstream lines(err);
    for (std::string line; std::getline(lines, line);) {
      if (line.find("level=error") != std::string::npos) errors.push_back(line);
    }
    ASSERT_EQ(errors.size(), 1u) << err;
    for (const std::string& part : std::vector<std::string>{
             "checkpoint " + c.checkpoint + " holds an actor-critic of " + c.stored,
             "(--plant " + c.plant + ") builds one of " + c.built, "not reinterpreted", "--fresh"}) {
      EXPECT_NE(errors[0].find(part), std::string::npos) << "missing \"" << part << "\" in: " << err;
    }
  }
  EXPECT_EQ(learner::read_checkpoint(shared), shared_bytes) << "a refused checkpoint is left as it was";

  // --fresh: starts from random weights with HUALEX's 4 states, and its checkpoint replaces the
  // old. Its start-up line names the settings changed from the preset, by key or by --learner-set,
  // in the setting list's order (the one set to the preset's own value is no change).
  {
    ServiceProcess learner(
        EXO_LEARNER_EXE,
        {"--plant", "hualex", "--joints", "4", "--checkpoint", shared, "--fresh",
         "--checkpoint-period-s", "60", "--learner-set", "actor_update_interval=2", "--target-mix",
         "0.1", "--learner-set", "discount=0.9"},
        kStateSizeDomain, "state_size", out + "/fresh");
    ASSERT_TRUE(wait_until(
        [&] { return learner.stderr_text().find("running: 4 joint(s)") != std::string::npos; }, 20s))
        << learner.stderr_text();
    EXPECT_NE(learner.stderr_text().find("4 states (theta, theta', theta'' and the joint's identity)"),
              std::string::npos)
        << learner.stderr_text();
    EXPECT_NE(learner.stderr_text().find(
                  "preset hualex changes: target_mix=0.1 actor_update_interval=2\""),
              std::string::npos)
        << learner.stderr_text();
    EXPECT_EQ(learner.signal_and_wait(SIGTERM, 10s), 0) << learner.stderr_text();
  }
  EXPECT_EQ(learning::checkpoint_state_dim(learner::read_checkpoint(shared)), 4);
}

}  // namespace
}  // namespace exo::fault_test
