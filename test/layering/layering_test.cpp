// The layering the build enforces, checked from the outside: no source under common/ or
// services/ names a sim/ header (however it spells the path), common/ names no service header,
// and the production executables (five services and exo-chain) link no OpenCV and contain no
// simulator symbol.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

const fs::path kRoot = EXO_SOURCE_DIR;
const fs::path kBin = fs::path(EXO_BINARY_DIR) / "bin";

bool is_source(const fs::path& p) {
  const auto e = p.extension();
  return e == ".hpp" || e == ".cpp" || e == ".h" || e == ".cc";
}

// Header paths relative to `dir` (e.g. "hualex_simulation.hpp", "nodes/node_plant.hpp").
std::set<std::string> headers_under(const fs::path& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file() && (e.path().extension() == ".hpp" || e.path().extension() == ".h")) {
      out.insert(fs::relative(e.path(), dir).generic_string());
    }
  }
  return out;
}

struct Include {
  fs::path file;
  int line;
  std::string target;
};

std::vector<Include> includes_under(const fs::path& dir) {
  static const std::regex kInclude(R"re(^\s*#\s*include\s*"([^"]+)")re");
  std::vector<Include> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file() || !is_source(e.path())) continue;
    std::ifstream in(e.path());
    std::string text;
    int n = 0;
    while (std::getline(in, text)) {
      ++n;
      std::smatch m;
      if (std::regex_search(text, m, kInclude)) out.push_back({e.path(), n, m[1]});
    }
  }
  return out;
}

// Where a quoted include resolves to: next to the including file first, else the spelled path.
fs::path resolve(const Include& inc) {
  const fs::path local = inc.file.parent_path() / inc.target;
  std::error_code ec;
  return fs::exists(local, ec) ? fs::weakly_canonical(local, ec) : fs::path(inc.target);
}

bool inside(const fs::path& p, const fs::path& dir) {
  const auto rel = fs::relative(p, dir);
  return !rel.empty() && rel.native().rfind("..", 0) != 0;
}

std::string run(const std::string& command) {
  std::string out;
  if (FILE* pipe = popen(command.c_str(), "r")) {
    std::array<char, 4096> buf{};
    size_t n;
    while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) out.append(buf.data(), n);
    pclose(pipe);
  }
  return out;
}

// A violation if `inc` names one of `forbidden` (relative to `forbidden_dir`) and does not
// resolve to a file outside it.
void check(const Include& inc, const fs::path& forbidden_dir,
           const std::set<std::string>& forbidden, std::vector<std::string>& violations) {
  const fs::path resolved = resolve(inc);
  const bool resolves_inside =
      resolved.is_absolute() && inside(resolved, fs::weakly_canonical(forbidden_dir));
  const bool local_elsewhere = resolved.is_absolute() && !resolves_inside;
  const std::string name = forbidden_dir.filename().string();
  const bool spelled = inc.target.rfind(name + "/", 0) == 0 ||
                       inc.target.find("/" + name + "/") != std::string::npos;
  if (resolves_inside || (!local_elsewhere && (spelled || forbidden.count(inc.target) != 0))) {
    violations.push_back(fs::relative(inc.file, kRoot).string() + ":" + std::to_string(inc.line) +
                         " includes \"" + inc.target + "\"");
  }
}

}  // namespace

TEST(Layering, CommonAndServicesNeverIncludeTheSimulator) {
  const auto sim_headers = headers_under(kRoot / "sim");
  ASSERT_TRUE(sim_headers.count("hualex_simulation.hpp"));  // the scan sees the simulator
  // Names that exist in common/ too are common's (e.g. a folder-qualified "gait/..." header).
  std::vector<std::string> violations;
  for (const char* dir : {"common", "services"}) {
    for (const auto& inc : includes_under(kRoot / dir))
      check(inc, kRoot / "sim", sim_headers, violations);
  }
  std::string list;
  for (const auto& v : violations) list += v + "\n";
  EXPECT_TRUE(violations.empty()) << list;
}

TEST(Layering, CommonNeverIncludesAService) {
  std::vector<std::string> violations;
  const auto service_headers = headers_under(kRoot / "services");
  for (const auto& inc : includes_under(kRoot / "common"))
    check(inc, kRoot / "services", service_headers, violations);
  std::string list;
  for (const auto& v : violations) list += v + "\n";
  EXPECT_TRUE(violations.empty()) << list;
}

TEST(Layering, TheCheckCatchesAnInclusionOfTheSimulator) {
  // The scan itself can fail: a file that includes a sim/ header three ways is reported 3 times.
  const fs::path dir = fs::temp_directory_path() / "exo_layering_probe";
  fs::create_directories(dir);
  {
    std::ofstream f(dir / "probe.cpp");
    f << "#include \"hualex_simulation.hpp\"\n#include \"sim/one_dof_simulation.hpp\"\n"
      << "#include \"" << (kRoot / "sim" / "pilot_motion.hpp").string()
      << "\"\n#include \"gait/terrain.hpp\"\n";
  }
  std::vector<std::string> violations;
  for (const auto& inc : includes_under(dir))
    check(inc, kRoot / "sim", headers_under(kRoot / "sim"), violations);
  fs::remove_all(dir);
  EXPECT_EQ(violations.size(), 3u);
}

TEST(Layering, ProductionExecutablesLinkNoSimulatorAndNoOpenCv) {
  for (const char* program :
       {"exo-gateway", "exo-estimator", "exo-gait", "exo-controller", "exo-learner", "exo-chain"}) {
    const fs::path path = kBin / program;
    ASSERT_TRUE(fs::exists(path)) << path;
    const std::string libraries = run("ldd '" + path.string() + "' 2>&1");
    ASSERT_NE(libraries.find("libc.so"), std::string::npos) << "ldd did not run: " << libraries;
    EXPECT_EQ(libraries.find("libopencv"), std::string::npos) << program << " links OpenCV:\n"
                                                              << libraries;
    // Static libraries leave no trace in ldd: look for the simulator's namespace in the symbols.
    const std::string symbols = run("nm -C '" + path.string() + "' 2>&1 | grep -c 'exo::sim::'");
    EXPECT_EQ(std::stoi(symbols.empty() ? "0" : symbols), 0)
        << program << " contains exo::sim:: symbols";
    const std::string controller_symbols =
        run("nm -C '" + path.string() + "' 2>&1 | grep -c 'exo::'");
    EXPECT_GT(std::stoi(controller_symbols.empty() ? "0" : controller_symbols), 0)
        << "nm saw no symbols";
  }
  // The monitor and exo-sim may plot: the check above would see OpenCV there.
  const std::string sim_libraries = run("ldd '" + (kBin / "exo-sim").string() + "' 2>&1");
  EXPECT_NE(sim_libraries.find("libopencv"), std::string::npos)
      << "exo-sim should plot with OpenCV";
}
