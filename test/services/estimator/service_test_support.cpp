#include "service_test_support.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

extern char** environ;

namespace exo::service_test {
namespace {

constexpr int kKilledBySignal = -1;
constexpr int kTimedOut = -2;

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

pid_t spawn(const std::string& executable, const std::vector<std::string>& arguments,
            const std::string& stdout_path, const std::string& stderr_path) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, stdout_path.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, stderr_path.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<std::string> storage;
  storage.push_back(executable);
  storage.insert(storage.end(), arguments.begin(), arguments.end());
  std::vector<char*> argv;
  for (auto& a : storage) argv.push_back(a.data());
  argv.push_back(nullptr);
  // The child inherits EXO_QOS_FILE as well, for services that read it.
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
    const pid_t done = waitpid(pid, &status, WNOHANG);
    if (done == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : kKilledBySignal;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return kTimedOut;
}

}  // namespace

std::uint32_t private_domain_id() { return 100U + static_cast<std::uint32_t>(getpid() % 100); }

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

std::string ServiceProcess::stdout_text() const { return read_file(stdout_path_); }
std::string ServiceProcess::stderr_text() const { return read_file(stderr_path_); }

int run_to_completion(const std::string& executable, const std::vector<std::string>& arguments,
                      std::string* stderr_text) {
  const std::string stem = std::string(EXO_BINARY_DIR) + "/svctest_run_" + std::to_string(getpid());
  const pid_t pid = spawn(executable, arguments, stem + ".stdout", stem + ".stderr");
  const int status = wait_for(pid, std::chrono::seconds(20));
  if (stderr_text != nullptr) *stderr_text = read_file(stem + ".stderr");
  return status;
}

}  // namespace exo::service_test
