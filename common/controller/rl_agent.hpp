#pragma once
// What chooses each joint's coefficients (alpha, P, D) at the RL rate and receives the
// transitions: the controller core's only view of learning. Two kinds exist:
//   SnapshotPolicyAgent (snapshot_policy_agent.hpp): the distributed setting; evaluates the
//     newest policy snapshot from the learner, explores, and queues transitions for it;
//   DdpgRlAgent / DiscreteQRlAgent (embedded_agents.hpp): a learner in the same process
//     (the simulator's experiments, a single-computer deployment), trained at every RL step.
#include "control/multi_controller_gains.hpp"
#include "control/sensitivity_amplification_controller.hpp"
#include "controller/transition.hpp"

namespace exo::controller {

class RlAgent {
 public:
  virtual ~RlAgent() = default;
  // The RL step that ended: one transition per joint. False: dropped (the core counts it).
  virtual bool observe(const TransitionRecord& transition) = 0;
  // Once per RL step, after its transitions and before its actions: an embedded learner trains.
  virtual void end_of_transitions() {}
  // The gains of `joint` for the RL step starting at now_s, from its estimated state (finite).
  // `defaults` are the joint's default gains. False: no action (the core holds the defaults).
  virtual bool act(int joint, const control::JointKinematics& state,
                   const control::MultiControllerGains& defaults, double now_s,
                   control::MultiControllerGains& gains) = 0;
};

}  // namespace exo::controller
