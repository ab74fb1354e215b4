#pragma once
// Policy snapshots from the learner to the 1 kHz loop. The DDS thread decodes each blob into a
// learning::Policy (allocating there) and hands it over through rt::PointerExchange; the control
// thread takes the newest by pointer without allocating, freeing or waiting, and a policy is never
// freed while the control thread may still use it (see rt/pointer_exchange.hpp for why).
// A blob that does not decode is rejected (counted, reason returned) and the policy in force stays.
// So is one whose action bounds leave the controller's own box (set_action_box: the plant's
// learner preset): a buggy or compromised learner cannot widen the gains (absurd alpha, P, D)
// with a correctly sealed snapshot. And one whose actor takes another state size than the
// plant's learner preset (set_state_size: 3 on the rig, 4 on HUALEX, whose policies also see the
// joint's identity): evaluated on the wrong inputs, it would choose gains for another state.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "learning/policy_snapshot.hpp"
#include "rt/pointer_exchange.hpp"

namespace exo::controller {

class PolicyHandover {
 public:
  // DDS thread. Empty string: accepted; else the reason it was rejected.
  std::string on_snapshot(const std::uint8_t* blob, std::size_t size);
  // Before the first snapshot: the box every snapshot's bounds must lie in (alpha, P, D). Unset:
  // any bounds the decoder accepts.
  void set_action_box(const std::array<double, 3>& low, const std::array<double, 3>& high);
  // Before the first snapshot: the state size (actor inputs) every snapshot must have. Unset: 3
  // or 4, whatever the decoder accepts.
  void set_state_size(int inputs);

  // Control thread: the newest policy if one arrived since the last call, else nullptr. After a
  // non-null return the previously returned policy must no longer be used (hand the new one to
  // the core at once).
  learning::Policy* take_newest() { return exchange_.acquire(); }

  std::uint64_t received() const { return received_.load(std::memory_order_relaxed); }
  std::uint64_t rejected() const { return rejected_.load(std::memory_order_relaxed); }
  // Of rejected(): decoded, but the action bounds leave the box.
  std::uint64_t out_of_box() const { return out_of_box_.load(std::memory_order_relaxed); }
  // Of rejected(): decoded, but the actor takes another state size than set_state_size()'s.
  std::uint64_t wrong_state_size() const { return wrong_state_size_.load(std::memory_order_relaxed); }
  // Accepted but replaced by a newer one before the control thread took it.
  std::uint64_t superseded() const { return exchange_.replaced_unseen(); }

 private:
  rt::PointerExchange<learning::Policy> exchange_;
  std::atomic<std::uint64_t> received_{0}, rejected_{0}, out_of_box_{0}, wrong_state_size_{0};
  int state_size_ = 0;  // 0: unset
  bool box_set_ = false;
  std::array<double, 3> box_low_{}, box_high_{};
};

}  // namespace exo::controller
