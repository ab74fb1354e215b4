#pragma once
// Service executables as child processes for the fault tests (label fault): on a DDS domain the
// test names (170-179 and 195-209: the fault tests' own ranges), a topic prefix of this test process, the
// repository's QoS file (deploy/qos/exo_qos.xml, profile exo_localhost: loopback only), no
// systemd and no real-time scheduling. The test itself joins the same domain and plays the
// missing peers.
#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "dds/context.hpp"

namespace exo::fault_test {

// The repository's QoS file.
std::string qos_file();
// "fault<pid>_<suite>": topics of this process never meet another's.
std::string topic_prefix(const std::string& suite);
// A participant of the test on `domain` (170..179, 195..209) with topic_prefix(suite).
dds::DdsContextConfig context_config(std::uint32_t domain, const std::string& suite, const std::string& name);
// A fresh directory for one test's files: <build>/test-output/fault/<name>.
std::string output_directory(const std::string& name);

class ServiceProcess {
 public:
  // Starts `executable arguments... --domain D --topic-prefix P --qos-file Q --notify-systemd
  // false --rt off`; stdout/stderr go to <log_stem>.stdout/.stderr.
  ServiceProcess(const std::string& executable, std::vector<std::string> arguments, std::uint32_t domain,
                 const std::string& suite, const std::string& log_stem);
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

// Polls `condition` every millisecond until it holds or `timeout` passed.
template <class Condition>
bool wait_until(Condition&& condition, std::chrono::milliseconds timeout) {
  const auto give_up = std::chrono::steady_clock::now() + timeout;
  while (!condition()) {
    if (std::chrono::steady_clock::now() > give_up) return false;
    struct timespec pause {0, 1'000'000};
    nanosleep(&pause, nullptr);
  }
  return true;
}

}  // namespace exo::fault_test
