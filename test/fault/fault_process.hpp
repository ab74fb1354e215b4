#pragma once
// Service executables as child processes for the fault tests (label fault): on a DDS domain the
// test names (170-179, 195-214 and 232-235: the fault tests' own ranges), a topic prefix of this
// test process, the repository's QoS file (deploy/qos/exo_qos.xml, profile exo_localhost:
// loopback only), no systemd and no real-time scheduling. The test itself joins the same domain
// and plays the missing peers.
#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "dds/context.hpp"
#include "dds/reader.hpp"
#include "dds/topic_spec.hpp"
#include "dds/wait.hpp"
#include "support/scaled_waits.hpp"

namespace exo::fault_test {

// The repository's QoS file.
std::string qos_file();
// "fault<pid>_<suite>": topics of this process never meet another's.
std::string topic_prefix(const std::string& suite);
// A participant of the test on `domain` (170..179, 195..214, 232..235) with topic_prefix(suite).
dds::DdsContextConfig context_config(std::uint32_t domain, const std::string& suite, const std::string& name);
// A fresh directory for one test's files: <build>/test-output/fault/<name>.
std::string output_directory(const std::string& name);

// A udp CAN bus of this process (tests running at once never share one): group
// 239.<group>.<pid bits 8-15>.<pid bits 0-7>, port port_base + (pid % pid_spread) * 2 + which.
// Each test file keeps its own group, base and spread; `which` separates its cases or ends.
std::string private_bus_uri(int group, int port_base, int pid_spread, int which = 0);

class ServiceProcess {
 public:
  // Starts `executable arguments... --domain D --topic-prefix P --qos-file Q --notify-systemd
  // false --rt RT`; stdout/stderr go to <log_stem>.stdout/.stderr. RT is off unless a test needs
  // a process's own timing (auto: SCHED_FIFO at the service's priority where permitted).
  ServiceProcess(const std::string& executable, std::vector<std::string> arguments,
                 std::uint32_t domain, const std::string& suite, const std::string& log_stem,
                 const std::string& rt = "off");
  ~ServiceProcess();  // SIGKILLs a child that is still running
  ServiceProcess(const ServiceProcess&) = delete;
  ServiceProcess& operator=(const ServiceProcess&) = delete;

  bool running();
  // Sends the signal and waits; the exit code, or -signal when it died of one, or kTimedOut.
  int signal_and_wait(int signal, std::chrono::milliseconds timeout);
  int wait(std::chrono::milliseconds timeout);
  std::string stderr_text() const;
  pid_t pid() const { return pid_; }

  static constexpr int kTimedOut = -1000;

 private:
  pid_t pid_ = -1;
  std::string stdout_path_, stderr_path_;
};

// Runs the executable with exactly these arguments to completion (at most 20 s): exit code
// (kTimedOut, -signal) and stderr.
int run_to_completion(const std::string& executable, const std::vector<std::string>& arguments, std::string* err);

// Polls `condition` every millisecond until it holds or `timeout` (scaled for the tree:
// support/time_scale.hpp) passed.
template <class Condition>
bool wait_until(Condition&& condition, std::chrono::milliseconds timeout) {
  const auto give_up = std::chrono::steady_clock::now() + test::scaled(timeout);
  while (!condition()) {
    if (std::chrono::steady_clock::now() > give_up) return false;
    struct timespec pause {0, 1'000'000};
    nanosleep(&pause, nullptr);
  }
  return true;
}

// Every sample of a topic the test reads, as a Record (the test's conversion of the message),
// stamped on arrival: Record has a `std::chrono::steady_clock::time_point received`.
template <class T, class TPubSub, class Record>
class RecordingReader {
 public:
  using Convert = std::function<Record(const T&)>;
  RecordingReader(dds::DdsContext& context, const dds::TopicSpec<T, TPubSub>& topic,
                  Convert convert)
      : convert_(std::move(convert)),
        reader_(context, topic, [this](const T& message, const dds::SampleMeta&) {
          Record record = convert_(message);
          record.received = std::chrono::steady_clock::now();
          std::lock_guard<std::mutex> lock(mutex_);
          records_.push_back(record);
        }) {}
  bool matched(std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
    return test::wait_for_matched(reader_, 1, timeout);
  }
  std::vector<Record> copy() {
    std::lock_guard<std::mutex> lock(mutex_);
    return records_;
  }
  // Waits until a record received at or after `after` satisfies `condition`.
  template <class Condition>
  bool wait_for(std::chrono::steady_clock::time_point after, Condition&& condition,
                std::chrono::milliseconds timeout) {
    return wait_until(
        [&] {
          std::lock_guard<std::mutex> lock(mutex_);
          for (auto it = records_.rbegin(); it != records_.rend() && it->received >= after; ++it) {
            if (condition(*it)) return true;
          }
          return false;
        },
        timeout);
  }

 private:
  Convert convert_;  // before reader_: its callback uses it
  std::mutex mutex_;
  std::vector<Record> records_;
  dds::Reader<T, TPubSub> reader_;  // last: destroyed first, no callback into a dead member
};

// The newest sample of a topic (e.g. a service's status).
template <class T, class TPubSub>
class LatestReader {
 public:
  LatestReader(dds::DdsContext& context, const dds::TopicSpec<T, TPubSub>& topic)
      : reader_(context, topic, [this](const T& message, const dds::SampleMeta&) {
          std::lock_guard<std::mutex> lock(mutex_);
          latest_ = message;
        }) {}
  std::optional<T> latest() {
    std::lock_guard<std::mutex> lock(mutex_);
    return latest_;
  }
  void forget() {
    std::lock_guard<std::mutex> lock(mutex_);
    latest_.reset();
  }
  // Waits for a sample satisfying `condition`; returns it (nullopt on timeout).
  template <class Condition>
  std::optional<T> wait_for(Condition&& condition, std::chrono::milliseconds timeout) {
    std::optional<T> found;
    wait_until(
        [&] {
          const auto sample = latest();
          if (sample && condition(*sample)) found = sample;
          return found.has_value();
        },
        timeout);
    return found;
  }

 private:
  std::mutex mutex_;
  std::optional<T> latest_;
  dds::Reader<T, TPubSub> reader_;  // last: destroyed first
};

}  // namespace exo::fault_test
