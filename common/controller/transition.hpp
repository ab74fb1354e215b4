#pragma once
// One RL transition of one joint, as the controller core produces it at the end of an RL step,
// and where it goes: to the distributed learner through the shell's ring and DDS, or straight to
// an embedded learner (embedded_agents.hpp). Doubles here; the wire format (idl/learning.idl)
// carries floats.
#include <array>
#include <cstdint>

namespace exo::controller {

struct TransitionRecord {
  uint32_t joint = 0;
  std::array<double, 3> state{};       // estimated (theta, theta', theta'') at the step's start
  std::array<double, 3> action{};      // (alpha, P, D) held over the step
  double reward = 0.0;                 // mean of -(k1 e^2 + k2 e'^2) over the step's samples
  std::array<double, 3> next_state{};  // at the step's end
};

// Takes transitions without blocking or allocating; false: dropped (the caller counts it).
class TransitionSink {
 public:
  virtual ~TransitionSink() = default;
  virtual bool push(const TransitionRecord& transition) = 0;
};

}  // namespace exo::controller
