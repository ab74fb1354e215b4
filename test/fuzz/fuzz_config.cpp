// libFuzzer target: the services' configuration parser (service::ServiceOptions: YAML file +
// command line, the same code every executable runs before anything else). Each input is written
// to a file and given as --config to a ServiceOptions with the common options and one option of
// each type a service declares (string, integer with a range, floating point, bool flag, list).
// Properties beyond "no crash, no UB" (ASan+UBSan): parse() returns normally (a bad file is a
// false return with exit code 2, never an exception or an abort), and the command line still
// wins over the file.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "service/service_options.hpp"

namespace {

std::string config_path() {
  static const std::string path = "/tmp/exo_fuzz_config_" + std::to_string(getpid()) + ".yaml";
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // Error lines go to stderr on every bad input; keep the fuzzer's own output readable.
  if (std::freopen("/dev/null", "w", stderr) == nullptr) return 0;
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  {
    std::FILE* file = std::fopen(config_path().c_str(), "wb");
    if (file == nullptr) return 0;
    std::fwrite(data, 1, size, file);
    std::fclose(file);
  }
  exo::service::ServiceOptions options("exo-fuzz", "configuration fuzzing");
  std::string name = "default";
  int count = 3;
  double gain = 1.5;
  bool flag = false;
  std::vector<std::string> list;
  options.add("name", name, "a string");
  options.add("count", count, "an integer")->check(CLI::Range(0, 100));
  options.add("gain", gain, "a number");
  options.add_flag("flag", flag, "a flag");
  options.add("list", list, "a list");
  std::string path = config_path();
  std::vector<std::string> args = {"exo-fuzz", "--config", path, "--count", "7"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  try {
    const bool ok = options.parse(static_cast<int>(argv.size()), argv.data());
    if (ok && count != 7) std::abort();                          // the command line wins
    if (!ok && options.exit_code() != exo::service::kExitConfig) std::abort();
  } catch (...) {
    std::abort();  // parse() reports, it does not throw
  }
  return 0;
}
