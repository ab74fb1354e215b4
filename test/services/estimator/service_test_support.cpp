#include "service_test_support.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include "support/child_process.hpp"

namespace exo::service_test {
namespace {

constexpr int kKilledBySignal = -1;
constexpr int kTimedOut = -2;

// The child's exit code, kKilledBySignal or kTimedOut.
int wait_for(pid_t pid, std::chrono::milliseconds timeout) {
  const std::optional<int> status = test::wait_child(pid, timeout);
  if (!status) return kTimedOut;
  return WIFEXITED(*status) ? WEXITSTATUS(*status) : kKilledBySignal;
}

// The services read EXO_QOS_FILE too: the child inherits it.
pid_t spawn(const std::string& executable, const std::vector<std::string>& arguments,
            const std::string& stdout_path, const std::string& stderr_path) {
  setenv("EXO_QOS_FILE", qos_file().c_str(), 1);
  return test::spawn_child(executable, arguments, stdout_path, stderr_path);
}

}  // namespace

std::uint32_t private_domain_id() { return 100U + static_cast<std::uint32_t>(getpid() % 60); }

std::string private_topic_prefix(const std::string& suite) {
  return "svctest" + std::to_string(getpid()) + "_" + suite;
}

std::string qos_file() { return std::string(EXO_SOURCE_DIR) + "/deploy/qos/exo_qos.xml"; }

dds::DdsContextConfig context_config(const std::string& suite, const std::string& name) {
  dds::DdsContextConfig c;
  c.domain_id = private_domain_id();
  c.topic_prefix = private_topic_prefix(suite);
  c.qos_file = qos_file();
  c.participant_name = name;
  // The services under test run with DDS-Security (their default): play their peers with the
  // build tree's "test" identity.
  c.security.enabled = true;
  c.security.dir = std::string(EXO_BINARY_DIR) + "/security";
  c.security.role = "test";
  return c;
}

ServiceProcess::ServiceProcess(const std::string& executable,
                               const std::vector<std::string>& arguments,
                               const std::string& suite, const std::string& output_stem)
    : stdout_path_(output_stem + ".stdout"), stderr_path_(output_stem + ".stderr") {
  std::vector<std::string> all = arguments;
  all.insert(all.end(), {"--domain", std::to_string(private_domain_id()), "--topic-prefix",
                         private_topic_prefix(suite), "--qos-file", qos_file(),
                         "--notify-systemd", "false"});
  pid_ = spawn(executable, all, stdout_path_, stderr_path_);
}

ServiceProcess::~ServiceProcess() {
  if (pid_ > 0 && running()) {
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
  }
}

bool ServiceProcess::running() {
  if (pid_ <= 0) return false;
  int status = 0;
  const pid_t done = waitpid(pid_, &status, WNOHANG);
  if (done == pid_) {
    pid_ = -1;
    return false;
  }
  return true;
}

int ServiceProcess::terminate_and_wait(std::chrono::milliseconds timeout) {
  if (pid_ <= 0) return -1;
  kill(pid_, SIGTERM);
  return wait(timeout);
}

bool ServiceProcess::kill_and_reap() {
  if (pid_ <= 0) return false;
  kill(pid_, SIGKILL);
  const bool reaped = wait_for(pid_, std::chrono::seconds(10)) == kKilledBySignal;
  if (reaped) pid_ = -1;
  return reaped;
}

int ServiceProcess::wait(std::chrono::milliseconds timeout) {
  if (pid_ <= 0) return -1;
  const int status = wait_for(pid_, timeout);
  if (status == kTimedOut) return -1;
  pid_ = -1;  // reaped
  return status;
}

std::string ServiceProcess::stdout_text() const { return test::read_text(stdout_path_); }
std::string ServiceProcess::stderr_text() const { return test::read_text(stderr_path_); }

int run_to_completion(const std::string& executable, const std::vector<std::string>& arguments,
                      std::string* stderr_text) {
  const std::string stem = std::string(EXO_BINARY_DIR) + "/svctest_run_" + std::to_string(getpid());
  const pid_t pid = spawn(executable, arguments, stem + ".stdout", stem + ".stderr");
  const int status = wait_for(pid, std::chrono::seconds(20));
  if (stderr_text != nullptr) *stderr_text = test::read_text(stem + ".stderr");
  return status;
}

}  // namespace exo::service_test
