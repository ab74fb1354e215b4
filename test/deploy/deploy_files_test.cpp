// The shipped configuration files parse and name only keys their services accept: each key is a
// key of the service's --print-config (its whole configuration schema), matched exactly -- not
// a substring of --help, where "p:" passed because "--plant" exists. Loading every file into its
// service, with the values, is test_service_config (label fault).
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

#include <yaml-cpp/yaml.h>

namespace fs = std::filesystem;

namespace {

std::string print_config_of(const std::string& exe) {
  std::string out;
  FILE* p = popen((exe + " --print-config").c_str(), "r");
  std::array<char, 4096> buf{};
  while (size_t n = fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
  pclose(p);
  return out;
}

}  // namespace

TEST(DeployFiles, EveryConfigKeyIsAConfigurationKeyOfItsService) {
  const fs::path config_dir = fs::path(EXO_SOURCE_DIR) / "deploy/config";
  int files = 0;
  for (const auto& entry : fs::directory_iterator(config_dir)) {
    if (entry.path().extension() != ".yaml") continue;
    const std::string service = "exo-" + entry.path().stem().string();
    const fs::path exe = fs::path(EXO_BINARY_DIR) / "bin" / service;
    SCOPED_TRACE(entry.path().string());
    ASSERT_TRUE(fs::exists(exe)) << exe;
    const YAML::Node schema = YAML::Load(print_config_of(exe.string()));
    ASSERT_TRUE(schema.IsMap()) << service << " --print-config";
    const YAML::Node root = YAML::LoadFile(entry.path().string());
    ASSERT_TRUE(root.IsMap());
    for (const auto& item : root) {
      const std::string key = item.first.as<std::string>();
      EXPECT_TRUE(schema[key]) << service << " has no configuration key " << key;
    }
    // Exact keys: the prefix of an option ("plan" of "plant") is not one.
    EXPECT_FALSE(schema["plan"]) << service;
    ++files;
  }
  EXPECT_EQ(files, 7);
}
