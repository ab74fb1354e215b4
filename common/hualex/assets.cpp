#include "hualex/assets.hpp"

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include "hualex/urdf_loader.hpp"

namespace exo::hualex {
namespace {

bool is_deploy_dir(const std::filesystem::path& dir) {
  std::error_code ec;
  return std::filesystem::exists(dir / "models" / "hualex.urdf", ec) &&
         std::filesystem::exists(dir / "data" / "normative_gait.csv", ec);
}

}  // namespace

HualexAssets HualexAssets::load(const std::string& deploy_dir) {
  const std::filesystem::path dir(deploy_dir);
  HualexAssets assets{load_exo_model(dir / "models" / "hualex.urdf"),
                      gait::load_normative_gait((dir / "data" / "normative_gait.csv").string()),
                      gait::GaitPatternGenerator()};
  assets.gait_patterns = gait::GaitPatternGenerator(assets.gait_data);
  return assets;
}

std::string find_deploy_dir() {
  std::vector<std::filesystem::path> candidates;
  if (const char* env = std::getenv("EXO_DEPLOY_DIR")) candidates.emplace_back(env);
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto bin = exe.parent_path();
    candidates.push_back(bin / ".." / "share" / "hualex");
    candidates.push_back(bin / ".." / ".." / "deploy");
    candidates.push_back(bin / ".." / "deploy");
  }
  candidates.emplace_back("deploy");
  std::string tried;
  for (const auto& c : candidates) {
    if (is_deploy_dir(c)) return std::filesystem::weakly_canonical(c, ec).string();
    tried += (tried.empty() ? "" : ", ") + c.string();
  }
  throw std::runtime_error(
      "cannot find the deploy folder (models/hualex.urdf, "
      "data/normative_gait.csv); tried " +
      tried + "; set EXO_DEPLOY_DIR to the repository's deploy/ folder");
}

}  // namespace exo::hualex
