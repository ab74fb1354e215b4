#include "fault_process.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <stdexcept>

#include "support/child_process.hpp"

namespace exo::fault_test {
namespace {

// The services read EXO_QOS_FILE too: the child inherits it.
pid_t spawn(const std::string& executable, const std::vector<std::string>& arguments, const std::string& stdout_path,
            const std::string& stderr_path) {
  setenv("EXO_QOS_FILE", qos_file().c_str(), 1);
  return test::spawn_child(executable, arguments, stdout_path, stderr_path);
}

// The exit code, -signal when it died of one, or ServiceProcess::kTimedOut.
int wait_for(pid_t pid, std::chrono::milliseconds timeout) {
  const std::optional<int> status = test::wait_child(pid, timeout);
  if (!status) return ServiceProcess::kTimedOut;
  return WIFEXITED(*status) ? WEXITSTATUS(*status) : -WTERMSIG(*status);
}

// 170..179: the fault tests of the controller and the learner; 195..199: the safety tests (the
// supervisor through the processes); 200..204: the CAN faults; 205..209: the hostile DDS
// participant and the command limits; 210..214: hostile commands through the gateway, the
// nodes' watchdog, hostile sensor frames, stalls (214); 232: the learner's checkpoint state size
// (Fast DDS's highest domain id).
void check_fault_domain(std::uint32_t domain) {
  if ((domain < 170 || domain > 179) && (domain < 195 || domain > 214) && domain != 232) {
    throw std::invalid_argument("the fault tests use DDS domains 170..179, 195..214 and 232");
  }
}

}  // namespace

std::string qos_file() { return std::string(EXO_SOURCE_DIR) + "/deploy/qos/exo_qos.xml"; }

std::string topic_prefix(const std::string& suite) { return "fault" + std::to_string(getpid()) + "_" + suite; }

dds::DdsContextConfig context_config(std::uint32_t domain, const std::string& suite, const std::string& name) {
  check_fault_domain(domain);
  dds::DdsContextConfig c;
  c.domain_id = domain;
  c.topic_prefix = topic_prefix(suite);
  c.qos_file = qos_file();
  c.participant_profile = "exo_localhost";
  c.participant_name = name;
  // The services under test run with DDS-Security (their default): their peers here use the
  // build tree's "test" identity.
  c.security.enabled = true;
  c.security.dir = std::string(EXO_BINARY_DIR) + "/security";
  c.security.role = "test";
  return c;
}

std::string output_directory(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::path(EXO_BINARY_DIR) / "test-output/fault" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

std::string private_bus_uri(int group, int port_base, int pid_spread, int which) {
  const int pid = static_cast<int>(getpid());
  return "udp://239." + std::to_string(group) + "." + std::to_string((pid >> 8) & 0xFF) + "." +
         std::to_string(pid & 0xFF) + ":" + std::to_string(port_base + (pid % pid_spread) * 2 + which);
}

ServiceProcess::ServiceProcess(const std::string& executable, std::vector<std::string> arguments,
                               std::uint32_t domain, const std::string& suite,
                               const std::string& log_stem, const std::string& rt)
    : stdout_path_(log_stem + ".stdout"), stderr_path_(log_stem + ".stderr") {
  check_fault_domain(domain);
  arguments.insert(arguments.end(),
                   {"--domain", std::to_string(domain), "--topic-prefix", topic_prefix(suite),
                    "--qos-file", qos_file(), "--participant-profile", "exo_localhost",
                    "--notify-systemd", "false", "--rt", rt});
  pid_ = spawn(executable, arguments, stdout_path_, stderr_path_);
}

ServiceProcess::~ServiceProcess() {
  if (running()) {
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
  }
}

bool ServiceProcess::running() {
  if (pid_ <= 0) return false;
  int status = 0;
  if (waitpid(pid_, &status, WNOHANG) == pid_) {
    pid_ = -1;
    return false;
  }
  return true;
}

int ServiceProcess::signal_and_wait(int signal, std::chrono::milliseconds timeout) {
  if (pid_ <= 0) return kTimedOut;
  kill(pid_, signal);
  return wait(timeout);
}

int ServiceProcess::wait(std::chrono::milliseconds timeout) {
  if (pid_ <= 0) return kTimedOut;
  const int code = wait_for(pid_, timeout);
  if (code != kTimedOut) pid_ = -1;
  return code;
}

std::string ServiceProcess::stderr_text() const { return test::read_text(stderr_path_); }

int run_to_completion(const std::string& executable, const std::vector<std::string>& arguments, std::string* err) {
  const std::string stem = std::string(EXO_BINARY_DIR) + "/fault_run_" + std::to_string(getpid());
  const pid_t pid = spawn(executable, arguments, stem + ".stdout", stem + ".stderr");
  const int code = wait_for(pid, std::chrono::seconds(20));
  if (code == ServiceProcess::kTimedOut) {
    kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
  }
  if (err != nullptr) *err = test::read_text(stem + ".stderr");
  return code;
}

}  // namespace exo::fault_test
