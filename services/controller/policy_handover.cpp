#include "policy_handover.hpp"

#include <exception>
#include <memory>
#include <string>

namespace exo::controller {
namespace {

// "4 inputs (the joint's state and identity)".
std::string describe_inputs(int n) {
  const std::string inputs = std::to_string(n) + " inputs";
  if (n == learning::Policy::kJointStateDim) return inputs + " (the joint's state)";
  if (n == learning::Policy::kJointIdentityStateDim) return inputs + " (the joint's state and identity)";
  return inputs;
}

}  // namespace

void PolicyHandover::set_action_box(const std::array<double, 3>& low,
                                    const std::array<double, 3>& high) {
  box_low_ = low;
  box_high_ = high;
  box_set_ = true;
}

void PolicyHandover::set_state_size(int inputs) { state_size_ = inputs; }

std::string PolicyHandover::on_snapshot(const std::uint8_t* blob, std::size_t size) {
  std::unique_ptr<learning::Policy> policy;
  try {
    policy = std::make_unique<learning::Policy>(learning::PolicySnapshot::decode(blob, size));
  } catch (const std::exception& e) {
    rejected_.fetch_add(1, std::memory_order_relaxed);
    return e.what();
  }
  if (state_size_ != 0 && policy->state_size() != state_size_) {
    rejected_.fetch_add(1, std::memory_order_relaxed);
    wrong_state_size_.fetch_add(1, std::memory_order_relaxed);
    return "policy v" + std::to_string(policy->policy_version()) + ": the actor takes " +
           describe_inputs(policy->state_size()) + ", this controller's plant " +
           describe_inputs(state_size_) + " (a snapshot of another plant's learner, or of an older one)";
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
