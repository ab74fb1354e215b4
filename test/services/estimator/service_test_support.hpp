#pragma once
// Shared by the service shell tests (estimator, gait, monitor): a private DDS domain and topic
// prefix per test process, and the service under test as a child process.
#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "dds/context.hpp"

namespace exo::service_test {

// 100 + pid % 60 (100..159, the unit tests' range), clear of the cluster's default domain 0 and
// of the fixed domains of the cluster, fault and deploy tests (160..232).
std::uint32_t private_domain_id();
// "svctest<pid>_<suite>": topics of this process never meet another's.
std::string private_topic_prefix(const std::string& suite);
// The repository's QoS file (EXO_SOURCE_DIR/deploy/qos/exo_qos.xml).
std::string qos_file();
dds::DdsContextConfig context_config(const std::string& suite, const std::string& name);

// The executable with its arguments plus the common DDS ones (--domain, --topic-prefix,
// --qos-file, --notify-systemd false), started with posix_spawn; stderr/stdout go to files.
class ServiceProcess {
 public:
  ServiceProcess(const std::string& executable, const std::vector<std::string>& arguments,
                 const std::string& suite, const std::string& output_stem);
  ~ServiceProcess();  // kills a child that is still running
  ServiceProcess(const ServiceProcess&) = delete;
  ServiceProcess& operator=(const ServiceProcess&) = delete;

  // Sends SIGTERM and waits; returns the exit status (WEXITSTATUS) or -1 on timeout/signal death.
  int terminate_and_wait(std::chrono::milliseconds timeout);
  // SIGKILL (no clean-up of its own: what is on disk is what it flushed) and reaps it; false if
  // it did not die of it within 10 s.
  bool kill_and_reap();
  // Waits for the child to exit by itself; -1 on timeout.
  int wait(std::chrono::milliseconds timeout);
  bool running();
  std::string stdout_text() const;
  std::string stderr_text() const;

 private:
  pid_t pid_ = -1;
  std::string stdout_path_;
  std::string stderr_path_;
};

// Runs the executable to completion with the given arguments (no DDS arguments added) and
// returns its exit status; stderr text into *stderr_text.
int run_to_completion(const std::string& executable, const std::vector<std::string>& arguments,
                      std::string* stderr_text);

}  // namespace exo::service_test
