#include "fault_process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

extern char** environ;

namespace exo::fault_test {
namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

pid_t spawn(const std::string& executable, const std::vector<std::string>& arguments, const std::string& stdout_path,
            const std::string& stderr_path) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, stdout_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<std::string> storage{executable};
  storage.insert(storage.end(), arguments.begin(), arguments.end());
  std::vector<char*> argv;
  for (auto& a : storage) argv.push_back(a.data());
  argv.push_back(nullptr);
  setenv("EXO_QOS_FILE", qos_file().c_str(), 1);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, executable.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::runtime_error("cannot start " + executable);
  return pid;
}

int wait_for(pid_t pid, std::chrono::milliseconds timeout) {
  const auto give_up = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < give_up) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) {
      return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return ServiceProcess::kTimedOut;
}

// 170..179: the fault tests of the controller and the learner; 195..199: the safety tests (the
// supervisor through the processes).
void check_fault_domain(std::uint32_t domain) {
  if ((domain < 170 || domain > 179) && (domain < 195 || domain > 199)) {
    throw std::invalid_argument("the fault tests use DDS domains 170..179 and 195..199");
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

ServiceProcess::ServiceProcess(const std::string& executable, std::vector<std::string> arguments,
                               std::uint32_t domain, const std::string& suite, const std::string& log_stem)
    : stdout_path_(log_stem + ".stdout"), stderr_path_(log_stem + ".stderr") {
  check_fault_domain(domain);
  arguments.insert(arguments.end(), {"--domain", std::to_string(domain), "--topic-prefix", topic_prefix(suite),
                                     "--qos-file", qos_file(), "--participant-profile", "exo_localhost",
                                     "--notify-systemd", "false", "--rt", "off"});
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

std::string ServiceProcess::stderr_text() const { return read_text(stderr_path_); }

int run_to_completion(const std::string& executable, const std::vector<std::string>& arguments, std::string* err) {
  const std::string stem = std::string(EXO_BINARY_DIR) + "/fault_run_" + std::to_string(getpid());
  const pid_t pid = spawn(executable, arguments, stem + ".stdout", stem + ".stderr");
  const int code = wait_for(pid, std::chrono::seconds(20));
  if (code == ServiceProcess::kTimedOut) {
    kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
  }
  if (err != nullptr) *err = read_text(stem + ".stderr");
  return code;
}

}  // namespace exo::fault_test
