#pragma once
// exo-sim as a child process for the experiment tests: its stdout, its stderr and its exit code,
// and the progress lines it reports. The test's target defines EXO_SIM_BINARY and EXO_BINARY_DIR.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace exo::sim_test {

inline std::vector<std::string> split_lines(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string line; std::getline(ss, line);) out.push_back(line);
  return out;
}

struct Result {
  int exit_code;
  std::string out, err;
};

// stdout through a pipe, stderr to a file: neither is a terminal, as in a script or CI.
inline Result exo_sim(const std::string& args, const std::string& name) {
  const std::string err_path = std::string(EXO_BINARY_DIR) + "/" + name + ".stderr";
  const std::string cmd = std::string(EXO_SIM_BINARY) + " " + args + " 2>" + err_path;
  Result r{};
  FILE* pipe = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf{};
  while (size_t n = fread(buf.data(), 1, buf.size(), pipe)) r.out.append(buf.data(), n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream e(err_path);
  std::stringstream ss;
  ss << e.rdbuf();
  r.err = ss.str();
  return r;
}

// "<label>: D/T runs (P %)..." lines; returns them in order.
inline std::vector<std::string> progress_lines(const std::string& err, const std::string& label) {
  std::vector<std::string> out;
  const std::regex line("^" + label + R"(: \d+/\d+ runs \(\d+ %\).*)");
  for (const auto& l : split_lines(err)) {
    if (std::regex_match(l, line)) out.push_back(l);
  }
  return out;
}

}  // namespace exo::sim_test
