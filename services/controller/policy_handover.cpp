#include "policy_handover.hpp"

#include <exception>
#include <memory>
#include <string>

namespace exo::controller {

void PolicyHandover::set_action_box(const std::array<double, 3>& low,
                                    const std::array<double, 3>& high) {
  box_low_ = low;
  box_high_ = high;
  box_set_ = true;
}

std::string PolicyHandover::on_snapshot(const std::uint8_t* blob, std::size_t size) {
  std::unique_ptr<learning::Policy> policy;
  try {
    policy = std::make_unique<learning::Policy>(learning::PolicySnapshot::decode(blob, size));
  } catch (const std::exception& e) {
    rejected_.fetch_add(1, std::memory_order_relaxed);
    return e.what();
  }
  if (box_set_) {
    static const char* const kNames[3] = {"alpha", "P", "D"};
    for (int i = 0; i < 3; ++i) {
      const double low = policy->action_low()[i], high = policy->action_high()[i];
      const auto k = static_cast<std::size_t>(i);
      if (!(low >= box_low_[k] && high <= box_high_[k])) {
        rejected_.fetch_add(1, std::memory_order_relaxed);
        out_of_box_.fetch_add(1, std::memory_order_relaxed);
        return "policy v" + std::to_string(policy->policy_version()) + ": action bounds of " +
               kNames[i] + " [" + std::to_string(low) + ", " + std::to_string(high) +
               "] leave the controller's box [" + std::to_string(box_low_[k]) + ", " +
               std::to_string(box_high_[k]) + "]";
      }
    }
  }
  // The newest arrival wins (one learner writer, reliable and ordered); a learner restarted
  // without its checkpoint starts again at low versions, and that is fine.
  exchange_.publish(std::move(policy));
  received_.fetch_add(1, std::memory_order_relaxed);
  return {};
}

}  // namespace exo::controller
