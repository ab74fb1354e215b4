// libFuzzer target: the policy snapshot decoder (what the controller runs on every snapshot that
// reaches it). Random bytes would almost never pass the CRC-32, so the harness decodes each input
// twice: as it is, and with its last 4 bytes replaced by the CRC of the rest (then the header,
// size, layer and bound checks behind the CRC are what gets fuzzed). Properties beyond "no crash,
// no UB" (ASan+UBSan): decode() either returns a 3 -> 3 or (joint identity) 4 -> 3 policy, or
// throws PolicySnapshotError
// (never another exception); a decoded policy acts without throwing, and what it acts is inside
// its action bounds and finite for a tanh actor (bounded hidden units, |weights| <= 1e6, state
// scales >= 1e-3: provably finite). A ReLU actor may overflow to a non-finite action; the
// controller rejects and counts those (SnapshotPolicyAgent, invalid_policy_actions), so for it
// only "finite implies inside the bounds" is required.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include <Eigen/Dense>

#include "learning/byte_codec.hpp"
#include "learning/policy_snapshot.hpp"

namespace {

void check(const std::uint8_t* data, std::size_t size) {
  try {
    exo::learning::Policy policy = exo::learning::PolicySnapshot::decode(data, size);
    if (policy.state_size() != 3 && policy.state_size() != 4) std::abort();
    // The knee's feature; a 3-input policy does not use it.
    const Eigen::Vector3d action = policy.act(Eigen::Vector3d(0.1, -0.2, 0.3), 1.0);
    const bool tanh_actor = policy.actor().hidden_activation() == exo::learning::Activation::kTanh;
    for (int i = 0; i < 3; ++i) {
      if (!std::isfinite(action[i])) {
        if (tanh_actor) std::abort();
        continue;
      }
      if (action[i] < policy.action_low()[i] - 1e-9 || action[i] > policy.action_high()[i] + 1e-9) {
        std::abort();
      }
    }
  } catch (const exo::learning::PolicySnapshotError&) {
    // rejected with a reason: the expected outcome for almost every input
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  check(data, size);
  if (size < 8) return 0;
  std::vector<std::uint8_t> sealed(data, data + size);
  const std::uint32_t crc = exo::learning::crc32(sealed.data(), size - 4);
  for (int i = 0; i < 4; ++i) sealed[size - 4 + i] = static_cast<std::uint8_t>(crc >> (8 * i));
  check(sealed.data(), sealed.size());
  return 0;
}
