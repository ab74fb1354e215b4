#pragma once
// Child processes for the tests that run the services as real processes: start one with its
// output in files, wait for it with a timeout, read what it wrote. The service, fault and chain
// test helpers build their process classes on these.
#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace exo::test {

// posix_spawn of `executable` with `arguments` (argv[0] is the executable), stdout and stderr
// into the two files (created or truncated), this process's environment. Throws
// std::runtime_error when it cannot start.
pid_t spawn_child(const std::string& executable, const std::vector<std::string>& arguments,
                  const std::string& stdout_path, const std::string& stderr_path);

// Waits up to `timeout` (scaled for the tree: support/time_scale.hpp) for `pid` to end and reaps it: its waitpid status, or nothing if it is
// still running.
std::optional<int> wait_child(pid_t pid, std::chrono::milliseconds timeout);

// The whole file ("" if it cannot be read).
std::string read_text(const std::string& path);

}  // namespace exo::test
