// Configuration through the processes, for all seven service executables (no DDS: --print-config
// and a rejected configuration both exit before any participant exists):
//   - every shipped deploy/config/*.yaml loads into its service, and --print-config gives back
//     each of its keys with its value; what it prints, fed back with --config, prints the same;
//   - the command line wins over the file;
//   - a bad configuration or command line (unknown key, wrong type, missing file, out-of-range
//     value) is exit 2 with one line on stderr naming the file (where there is one), the key and
//     the reason.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kServices = {"exo-gateway",    "exo-estimator", "exo-gait",
                                            "exo-controller", "exo-learner",   "exo-monitor",
                                            "exo-sim-nodes"};

// Per service: a key of its own, two valid values of it (file, command line), and a value out of
// its range.
struct ServiceKey {
  std::string key, file_value, command_line_value, out_of_range;
};
const std::map<std::string, ServiceKey> kServiceKeys = {
    {"exo-gateway", {"node_timeout_ms", "12.5", "30.0", "-1"}},
    {"exo-estimator", {"jerk_density", "5000.0", "250000.0", "0"}},
    {"exo-gait", {"load_on_fraction", "0.25", "0.3", "1.5"}},
    {"exo-controller", {"state_timeout_ms", "25.0", "40.0", "-5"}},
    {"exo-learner", {"joints", "1", "4", "9"}},
    {"exo-monitor", {"plot_period_s", "3.5", "7.0", "0"}},
    {"exo-sim-nodes", {"model_error", "0.2", "0.15", "2"}},
};

struct ProcessResult {
  int code = -1;
  std::string out, err;
};

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

fs::path scratch() {
  const fs::path dir = fs::temp_directory_path() / ("exo_config_test_" + std::to_string(getpid()));
  fs::create_directories(dir);
  return dir;
}

ProcessResult run_service(const std::string& service, const std::vector<std::string>& args) {
  const fs::path dir = scratch();
  std::string command = std::string(EXO_BIN_DIR) + "/" + service;
  for (const auto& a : args) command += " '" + a + "'";
  command += " >" + (dir / "out").string() + " 2>" + (dir / "err").string();
  ProcessResult r;
  const int status = std::system(command.c_str());
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_text(dir / "out");
  r.err = read_text(dir / "err");
  return r;
}

fs::path write_config(const std::string& name, const std::string& text) {
  const fs::path path = scratch() / name;
  std::ofstream(path) << text;
  return path;
}

// The same value in YAML: numbers compared as numbers (20 == 20.0), everything else as text.
bool same_value(const YAML::Node& a, const YAML::Node& b) {
  if (a.IsSequence() && b.IsSequence()) {
    if (a.size() != b.size()) return false;
    for (size_t i = 0; i < a.size(); ++i) {
      if (!same_value(a[i], b[i])) return false;
    }
    return true;
  }
  if (!a.IsScalar() || !b.IsScalar()) return false;
  char* end_a = nullptr;
  char* end_b = nullptr;
  const double x = std::strtod(a.Scalar().c_str(), &end_a);
  const double y = std::strtod(b.Scalar().c_str(), &end_b);
  if (!a.Scalar().empty() && !b.Scalar().empty() && *end_a == '\0' && *end_b == '\0') return x == y;
  return a.Scalar() == b.Scalar();
}

int lines(const std::string& text) {
  int n = 0;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) n += !line.empty();
  return n;
}

}  // namespace

TEST(ServiceConfig, EveryShippedConfigLoadsIntoItsServiceAndRoundTrips) {
  int files = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(EXO_SOURCE_DIR) / "deploy/config")) {
    if (entry.path().extension() != ".yaml") continue;
    const std::string service = "exo-" + entry.path().stem().string();
    SCOPED_TRACE(entry.path().string());
    const ProcessResult printed = run_service(service, {"--config", entry.path().string(), "--print-config"});
    ASSERT_EQ(printed.code, 0) << printed.err;
    EXPECT_EQ(printed.err, "");
    const YAML::Node shipped = YAML::LoadFile(entry.path().string());
    const YAML::Node effective = YAML::Load(printed.out);
    ASSERT_TRUE(shipped.IsMap());
    ASSERT_TRUE(effective.IsMap()) << printed.out;
    for (const auto& item : shipped) {
      const auto key = item.first.as<std::string>();
      ASSERT_TRUE(effective[key]) << service << " does not print key " << key << ":\n" << printed.out;
      EXPECT_TRUE(same_value(item.second, effective[key]))
          << key << ": file " << YAML::Dump(item.second) << ", effective " << YAML::Dump(effective[key]);
    }
    // A key the file does not set comes out with the service's default, and the whole printout
    // is a configuration that gives itself back.
    EXPECT_GT(effective.size(), shipped.size()) << printed.out;
    const fs::path again = write_config(entry.path().stem().string() + ".effective.yaml", printed.out);
    const ProcessResult reprinted = run_service(service, {"--config", again.string(), "--print-config"});
    ASSERT_EQ(reprinted.code, 0) << reprinted.err;
    EXPECT_EQ(reprinted.out, printed.out);
    ++files;
  }
  EXPECT_EQ(files, 7);
}

TEST(ServiceConfig, DefaultsPrintAndReadBack) {
  for (const auto& service : kServices) {
    SCOPED_TRACE(service);
    const ProcessResult printed = run_service(service, {"--print-config"});
    ASSERT_EQ(printed.code, 0) << printed.err;
    const YAML::Node effective = YAML::Load(printed.out);
    EXPECT_EQ(effective["domain"].as<int>(), 0);
    EXPECT_EQ(effective["log_level"].as<std::string>(), "info");
    EXPECT_EQ(effective["cpu_affinity"].as<std::string>(), "");
    EXPECT_TRUE(effective[kServiceKeys.at(service).key]) << printed.out;
    const fs::path again = write_config("defaults.yaml", printed.out);
    const ProcessResult reprinted = run_service(service, {"--config", again.string(), "--print-config"});
    ASSERT_EQ(reprinted.code, 0) << reprinted.err;
    EXPECT_EQ(reprinted.out, printed.out);
  }
}

TEST(ServiceConfig, TheCommandLineWinsOverTheFile) {
  for (const auto& service : kServices) {
    SCOPED_TRACE(service);
    const ServiceKey& own = kServiceKeys.at(service);
    const fs::path file = write_config("override.yaml", "domain: 171\nlog_level: warn\npeers: [127.0.0.1]\n" +
                                                            own.key + ": " + own.file_value + "\n");
    const ProcessResult from_file = run_service(service, {"--config", file.string(), "--print-config"});
    ASSERT_EQ(from_file.code, 0) << from_file.err;
    const YAML::Node f = YAML::Load(from_file.out);
    EXPECT_EQ(f["domain"].as<int>(), 171);
    EXPECT_EQ(f["log_level"].as<std::string>(), "warn");
    ASSERT_EQ(f["peers"].size(), 1U);
    EXPECT_EQ(f["peers"][0].as<std::string>(), "127.0.0.1");
    EXPECT_TRUE(same_value(f[own.key], YAML::Load(own.file_value))) << from_file.out;

    const ProcessResult both = run_service(service, {"--config", file.string(), "--domain", "172", "--" + [&] {
                                             std::string flag = own.key;
                                             for (char& c : flag) c = c == '_' ? '-' : c;
                                             return flag;
                                           }(), own.command_line_value, "--print-config"});
    ASSERT_EQ(both.code, 0) << both.err;
    const YAML::Node b = YAML::Load(both.out);
    EXPECT_EQ(b["domain"].as<int>(), 172) << "command line wins";
    EXPECT_TRUE(same_value(b[own.key], YAML::Load(own.command_line_value))) << both.out;
    EXPECT_EQ(b["log_level"].as<std::string>(), "warn") << "the file still sets what the command line does not";
  }
}

TEST(ServiceConfig, BadConfigurationIsOneLineNamingFileKeyAndReasonAndExitTwo) {
  struct Case {
    std::string name;
    std::string yaml;                // a config file with this text, or
    std::vector<std::string> args;   // these arguments (no file)
    std::vector<std::string> named;  // what the line must name
  };
  for (const auto& service : kServices) {
    const ServiceKey& own = kServiceKeys.at(service);
    std::string flag = "--" + own.key;
    for (char& c : flag) c = c == '_' ? '-' : c;
    const std::vector<Case> cases = {
        {"unknown key", "domain: 3\nno_such_key: 1\n", {}, {"no_such_key", "unknown"}},
        {"wrong type (number)", "domain: many\n", {}, {"domain", "many"}},
        {"wrong type (list for a value)", "topic_prefix: [a, b]\n", {}, {"topic_prefix", "list"}},
        {"wrong type (mapping)", "log_level: {level: info}\n", {}, {"log_level", "mapping"}},
        {"no value", "rt:\n", {}, {"rt", "no value"}},
        {"not a mapping", "- domain\n", {}, {"mapping"}},
        {"out of range (common)", "rt_priority: 120\n", {}, {"rt_priority", "120"}},
        {"not one of the choices", "log_level: loud\n", {}, {"log_level", "loud"}},
        {"out of range (" + own.key + ")", own.key + ": " + own.out_of_range + "\n", {}, {own.key, own.out_of_range}},
        {"missing file", "", {"--config", "/nonexistent/exo.yaml"}, {"--config", "/nonexistent/exo.yaml"}},
        {"unknown option", "", {"--no-such-option", "1"}, {"--no-such-option"}},
        {"wrong type on the command line", "", {"--domain", "many"}, {"--domain", "many"}},
        {"out of range on the command line", "", {flag, own.out_of_range}, {flag, own.out_of_range}},
    };
    for (const auto& c : cases) {
      SCOPED_TRACE(service + ": " + c.name);
      std::vector<std::string> args = c.args;
      std::string file;
      if (!c.yaml.empty()) {
        file = write_config("bad.yaml", c.yaml).string();
        args = {"--config", file};
      }
      // Were the bad value accepted, --print-config would exit 0 before any DDS participant.
      args.push_back("--print-config");
      const ProcessResult r = run_service(service, args);
      EXPECT_EQ(r.code, 2) << r.out << r.err;
      EXPECT_EQ(r.out, "");
      EXPECT_EQ(lines(r.err), 1) << r.err;
      if (!file.empty()) {
        EXPECT_NE(r.err.find(file), std::string::npos) << "names the file: " << r.err;
      }
      for (const auto& word : c.named) {
        EXPECT_NE(r.err.find(word), std::string::npos) << "names " << word << ": " << r.err;
      }
    }
  }
}
