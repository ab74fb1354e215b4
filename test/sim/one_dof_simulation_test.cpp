// The composed 1-DOF loop: the controllers do what the paper says they do.
#include <gtest/gtest.h>

#include <cmath>

#include "one_dof_simulation.hpp"

using namespace exo;
using namespace exo::sim;

namespace {

OneDofRunResult run(control::ControllerMode mode, control::MultiControllerGains gains,
                    double model_error = 0.0, double duration = 10.0, bool trace = false) {
  OneDofScenario sc;
  sc.controller = mode;
  sc.gains = gains;
  sc.model_error = model_error;
  sc.duration_s = duration;
  return run_one_dof(sc, nullptr, trace);
}

}  // namespace

// Closed loop, perfect model, estimated state: the pilot's torque is 1/alpha of the load
// L = J th'' + B th' + m g l sin th of the exo's actual motion. Tolerance 10 %: the estimator's
// lag and quantisation noise make L^ differ slightly from L.
TEST(OneDofSimulation, SacMakesThePilotCarryOneOverAlphaOfTheLoad) {
  rig::OneDofParameters p;
  for (double alpha : {2.0, 4.0}) {
    const auto r = run(control::ControllerMode::kSac, {alpha, 0, 0}, 0.0, 6.0, true);
    ASSERT_FALSE(r.diverged);
    double load2 = 0, pilot2 = 0;
    for (size_t k = 2000; k + 1 < r.trace.size(); ++k) {
      const auto& s = r.trace[k];
      const double acc = (r.trace[k + 1].exo_velocity - r.trace[k - 1].exo_velocity) / 0.002;
      const double load = p.inertia_kg_m2 * acc + p.damping_nms_per_rad * s.exo_velocity +
                          rig::gravity_torque(p, s.exo_position);
      load2 += load * load;
      pilot2 += s.interaction_torque * s.interaction_torque;
    }
    EXPECT_NEAR(std::sqrt(pilot2 / load2), 1.0 / alpha, 0.1 / alpha) << "alpha " << alpha;
  }
}

TEST(OneDofSimulation, SacClearlyReducesInteractionTorqueAndError) {
  const auto none = run(control::ControllerMode::kNone, {1, 0, 0});
  const auto sac = run(control::ControllerMode::kSac, {4, 0, 0});
  EXPECT_LT(sac.whole_run.rms_interaction_torque_nm, 0.4 * none.whole_run.rms_interaction_torque_nm);
  EXPECT_LT(sac.whole_run.nmse, 0.2 * none.whole_run.nmse);
  // The unassisted exo is a heavy, damped load: nMSE of a few per cent.
  EXPECT_GT(none.whole_run.nmse, 0.02);
  EXPECT_EQ(none.whole_run.max_abs_torque_nm, 0.0);
}

TEST(OneDofSimulation, PdOnThePredictionHelpsButCannotFollowTheDeviation) {
  const auto none = run(control::ControllerMode::kNone, {1, 0, 0});
  const auto pd = run(control::ControllerMode::kPd, {1, 60, 2});
  EXPECT_LT(pd.whole_run.nmse, none.whole_run.nmse);
  EXPECT_GT(pd.whole_run.nmse, 0.002);  // the pilot deviates from the prediction
}

TEST(OneDofSimulation, ModelErrorDegradesSac) {
  const auto exact = run(control::ControllerMode::kSac, {4, 0, 0}, 0.0);
  const auto wrong = run(control::ControllerMode::kSac, {4, 0, 0}, 0.2);
  EXPECT_GT(wrong.whole_run.nmse, 1.5 * exact.whole_run.nmse);
}

TEST(OneDofSimulation, DeterministicAndCountsSteps) {
  const auto a = run(control::ControllerMode::kMulti, {4, 20, 1}, 0.1, 2.0);
  const auto b = run(control::ControllerMode::kMulti, {4, 20, 1}, 0.1, 2.0);
  EXPECT_EQ(a.steps, 2000u);
  EXPECT_DOUBLE_EQ(a.sim_seconds, 2.0);
  EXPECT_EQ(a.whole_run.mse_rad2, b.whole_run.mse_rad2);
}

// An agent that records what the controller core gives it and holds fixed gains.
class RecordingAgent : public controller::RlAgent {
 public:
  bool observe(const controller::TransitionRecord& t) override {
    EXPECT_LE(t.reward, 0.0);
    last_reward = t.reward;
    ++transitions;
    return true;
  }
  bool act(int, const control::JointKinematics&, const control::MultiControllerGains&, double,
           control::MultiControllerGains& gains) override {
    ++calls;
    gains = {2.0, 10.0, 0.5};
    return true;
  }
  int calls = 0, transitions = 0;
  double last_reward = 1.0;
};

TEST(OneDofSimulation, TheAgentIsAskedEveryRlPeriodAndGainsAreHeld) {
  OneDofScenario sc;
  sc.duration_s = 1.0;
  RecordingAgent agent;
  const auto r = run_one_dof(sc, &agent, true);
  EXPECT_EQ(agent.calls, 100);  // 10 ms over 1 s
  EXPECT_EQ(agent.transitions, 99);  // every step but the last ended inside the run
  EXPECT_LT(agent.last_reward, 0.0);
  for (const auto& s : r.trace) EXPECT_EQ(s.alpha, 2.0);
}

TEST(OneDofSimulation, SlowEstimatorMakesHighAlphaUnstable) {
  OneDofScenario sc;
  sc.controller = control::ControllerMode::kSac;
  sc.gains = {16, 0, 0};
  sc.duration_s = 10;
  const auto fast = run_one_dof(sc);
  sc.estimator.jerk_density = 1e2;
  const auto slow = run_one_dof(sc);
  EXPECT_LT(fast.whole_run.nmse, 0.001);
  EXPECT_GT(slow.whole_run.nmse, 0.05);  // limit cycle against the torque limit
  EXPECT_GT(slow.saturations, 100u);
}
