#include "policy_handover.hpp"

#include <exception>
#include <memory>

namespace exo::controller {

std::string PolicyHandover::on_snapshot(const std::uint8_t* blob, std::size_t size) {
  try {
    // The newest arrival wins (one learner writer, reliable and ordered); a learner restarted
    // without its checkpoint starts again at low versions, and that is fine.
    exchange_.publish(
        std::make_unique<learning::Policy>(learning::PolicySnapshot::decode(blob, size)));
    received_.fetch_add(1, std::memory_order_relaxed);
    return {};
  } catch (const std::exception& e) {
    rejected_.fetch_add(1, std::memory_order_relaxed);
    return e.what();
  }
}

}  // namespace exo::controller
