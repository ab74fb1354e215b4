#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <urdf_parser/urdf_parser.h>
#include <Eigen/Eigenvalues>

#include "hualex/leg_dynamics.hpp"
#include "hualex/pilot_scaling.hpp"
#include "hualex/urdf_loader.hpp"
#include "reference_leg.hpp"
#include "test_paths.hpp"

namespace exo::hualex {
namespace {

constexpr double kG = kStandardGravity_m_s2;
constexpr double kLean = 0.15;   // rad, backpack tilted forward in the swing tests
constexpr double kSlope = 0.10;  // rad, uphill ground in the stance tests

// Random joint states inside (slightly beyond) the URDF ranges.
template <int N>
Eigen::Matrix<double, N, 1> random_vector(std::mt19937& rng, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) v(i) = u(rng);
  return v;
}

class LegDynamics : public ::testing::Test {
 protected:
  void SetUp() override {
    exo_ = load_exo_model(test::hualex_urdf_path());
    urdf_ = urdf::parseURDFFile(test::hualex_urdf_path());
    ASSERT_TRUE(urdf_);
    reference_ = test::read_reference_leg(*urdf_, "right");
    load_.backpack_share = 0.5;
    load_.pilot_torso_mass_kg = 20.0;
    load_.pilot_torso_com_from_hip_m = Eigen::Vector2d(0.03, 0.30);
    reference_load_.backpack_share = load_.backpack_share;
    reference_load_.torso_mass_kg = load_.pilot_torso_mass_kg;
    reference_load_.torso_from_hip_xz_m = load_.pilot_torso_com_from_hip_m;
  }

  SwingLegModel swing() const { return make_swing_leg_model(exo_.right, kLean); }
  StanceLegModel stance() const { return make_stance_leg_model(exo_, Side::kRight, load_, kSlope); }

  double swing_lagrangian(const Eigen::Vector2d& q, const Eigen::Vector2d& qd) const {
    return test::swing_energies(reference_, kLean, q, qd, kG).lagrangian();
  }
  double stance_lagrangian(const Eigen::Vector3d& q, const Eigen::Vector3d& qd) const {
    return test::stance_energies(reference_, reference_load_, kSlope, q, qd, kG).lagrangian();
  }

  ExoModel exo_;
  urdf::ModelInterfaceSharedPtr urdf_;
  test::ReferenceLeg reference_;
  StanceLoad load_;
  test::ReferenceLoad reference_load_;
};

template <int N>
void expect_symmetric_positive_definite(const Eigen::Matrix<double, N, N>& m) {
  EXPECT_LT((m - m.transpose()).cwiseAbs().maxCoeff(), 1e-12 * m.cwiseAbs().maxCoeff());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> eig(m);
  EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0) << m;
}

TEST_F(LegDynamics, MassMatrixIsSymmetricPositiveDefinite) {
  std::mt19937 rng(1);
  const SwingLegModel sw = swing();
  const StanceLegModel st = stance();
  SwingLegWorkspace ws2;
  StanceLegWorkspace ws3;
  for (int i = 0; i < 200; ++i) {
    compute_swing_dynamics(sw, ws2, random_vector<2>(rng, -3.2, 3.2), random_vector<2>(rng, -5, 5));
    expect_symmetric_positive_definite<2>(ws2.mass_matrix);
    compute_stance_dynamics(st, ws3, random_vector<3>(rng, -3.2, 3.2),
                            random_vector<3>(rng, -5, 5));
    expect_symmetric_positive_definite<3>(ws3.mass_matrix);
  }
}

// M' - 2C is skew-symmetric, with M' = dM/dq . q' by central differences along q'.
template <int N, typename Model>
void check_skew(const Model& model, std::mt19937& rng) {
  PlanarChainWorkspace<N> ws;
  constexpr double h = 1e-6;
  for (int i = 0; i < 100; ++i) {
    const auto q = random_vector<N>(rng, -2.0, 2.0);
    const auto qd = random_vector<N>(rng, -4.0, 4.0);
    compute_dynamics(model, ws, Eigen::Matrix<double, N, 1>(q + h * qd), qd);
    const Eigen::Matrix<double, N, N> m_plus = ws.mass_matrix;
    compute_dynamics(model, ws, Eigen::Matrix<double, N, 1>(q - h * qd), qd);
    const Eigen::Matrix<double, N, N> m_minus = ws.mass_matrix;
    compute_dynamics(model, ws, q, qd);
    const Eigen::Matrix<double, N, N> m_dot = (m_plus - m_minus) / (2 * h);
    const Eigen::Matrix<double, N, N> n = m_dot - 2.0 * ws.coriolis_matrix;
    const double scale = m_dot.cwiseAbs().maxCoeff() + ws.coriolis_matrix.cwiseAbs().maxCoeff();
    ASSERT_GT(scale, 1e-3);  // the identity must not hold trivially
    EXPECT_LT((n + n.transpose()).cwiseAbs().maxCoeff(), 1e-7 * scale) << n;
  }
}

TEST_F(LegDynamics, MdotMinusTwoCIsSkewSymmetric) {
  std::mt19937 rng(2);
  check_skew<2>(swing(), rng);
  check_skew<3>(stance(), rng);
}

TEST_F(LegDynamics, GravityTorqueIsTheGradientOfPotentialEnergy) {
  // The potential comes from the independent 3-D reference, so this also checks the geometry.
  std::mt19937 rng(3);
  const SwingLegModel sw = swing();
  const StanceLegModel st = stance();
  SwingLegWorkspace ws2;
  StanceLegWorkspace ws3;
  constexpr double h = 1e-6;
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector2d q2 = random_vector<2>(rng, -2.0, 2.0);
    compute_swing_dynamics(sw, ws2, q2, Eigen::Vector2d::Zero());
    for (int j = 0; j < 2; ++j) {
      const Eigen::Vector2d dq = h * Eigen::Vector2d::Unit(j);
      const double v_plus = -swing_lagrangian(q2 + dq, Eigen::Vector2d::Zero());
      const double v_minus = -swing_lagrangian(q2 - dq, Eigen::Vector2d::Zero());
      EXPECT_NEAR(ws2.gravity_torque(j), (v_plus - v_minus) / (2 * h), 1e-6);
    }
    const Eigen::Vector3d q3 = random_vector<3>(rng, -2.0, 2.0);
    compute_stance_dynamics(st, ws3, q3, Eigen::Vector3d::Zero());
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d dq = h * Eigen::Vector3d::Unit(j);
      const double v_plus = -stance_lagrangian(q3 + dq, Eigen::Vector3d::Zero());
      const double v_minus = -stance_lagrangian(q3 - dq, Eigen::Vector3d::Zero());
      EXPECT_NEAR(ws3.gravity_torque(j), (v_plus - v_minus) / (2 * h), 1e-6);
    }
    // The library's own potential differs from the reference's only by a constant.
    EXPECT_NEAR(potential_energy(sw, q2) - potential_energy(sw, Eigen::Vector2d::Zero()),
                -swing_lagrangian(q2, Eigen::Vector2d::Zero()) +
                    swing_lagrangian(Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()),
                1e-9);
  }
}

// tau_i = d/dt dL/dqd_i - dL/dq_i, every derivative by central finite differences of the
// reference Lagrangian along the trajectory q(t) = q + t qd + t^2/2 qdd.
template <int N, typename Lagrangian>
Eigen::Matrix<double, N, 1> euler_lagrange_torque(const Lagrangian& lagrangian,
                                                  const Eigen::Matrix<double, N, 1>& q,
                                                  const Eigen::Matrix<double, N, 1>& qd,
                                                  const Eigen::Matrix<double, N, 1>& qdd) {
  using Vector = Eigen::Matrix<double, N, 1>;
  constexpr double dv = 1e-3;  // L is quadratic in qd: central differences are exact there
  constexpr double dq = 1e-6;
  constexpr double dt = 1e-4;
  const auto momentum = [&](const Vector& qq, const Vector& vv) {
    Vector p;
    for (int i = 0; i < N; ++i) {
      const Vector e = dv * Vector::Unit(i);
      p(i) = (lagrangian(qq, Vector(vv + e)) - lagrangian(qq, Vector(vv - e))) / (2 * dv);
    }
    return p;
  };
  const Vector p_later = momentum(q + dt * qd + 0.5 * dt * dt * qdd, qd + dt * qdd);
  const Vector p_earlier = momentum(q - dt * qd + 0.5 * dt * dt * qdd, qd - dt * qdd);
  Vector tau = (p_later - p_earlier) / (2 * dt);
  for (int i = 0; i < N; ++i) {
    const Vector e = dq * Vector::Unit(i);
    tau(i) -= (lagrangian(Vector(q + e), qd) - lagrangian(Vector(q - e), qd)) / (2 * dq);
  }
  return tau;
}

TEST_F(LegDynamics, InverseDynamicsAgreesWithTheNumericallyDifferentiatedLagrangian) {
  std::mt19937 rng(4);
  const SwingLegModel sw = swing();
  const StanceLegModel st = stance();
  SwingLegWorkspace ws2;
  StanceLegWorkspace ws3;
  const auto l2 = [&](const Eigen::Vector2d& q, const Eigen::Vector2d& qd) {
    return swing_lagrangian(q, qd);
  };
  const auto l3 = [&](const Eigen::Vector3d& q, const Eigen::Vector3d& qd) {
    return stance_lagrangian(q, qd);
  };
  for (int i = 0; i < 30; ++i) {
    const Eigen::Vector2d q2 = random_vector<2>(rng, -2.0, 2.0);
    const Eigen::Vector2d qd2 = random_vector<2>(rng, -5.0, 5.0);
    const Eigen::Vector2d qdd2 = random_vector<2>(rng, -30.0, 30.0);
    const Eigen::Vector2d expected2 = euler_lagrange_torque<2>(l2, q2, qd2, qdd2);
    const Eigen::Vector2d tau2 = inverse_dynamics(sw, ws2, q2, qd2, qdd2);
    EXPECT_LT((tau2 - expected2).cwiseAbs().maxCoeff(), 1e-4)
        << tau2.transpose() << " vs " << expected2.transpose();

    const Eigen::Vector3d q3 = random_vector<3>(rng, -2.0, 2.0);
    const Eigen::Vector3d qd3 = random_vector<3>(rng, -5.0, 5.0);
    const Eigen::Vector3d qdd3 = random_vector<3>(rng, -30.0, 30.0);
    const Eigen::Vector3d expected3 = euler_lagrange_torque<3>(l3, q3, qd3, qdd3);
    const Eigen::Vector3d tau3 = inverse_dynamics(st, ws3, q3, qd3, qdd3);
    EXPECT_LT((tau3 - expected3).cwiseAbs().maxCoeff(), 1e-4)
        << tau3.transpose() << " vs " << expected3.transpose();
  }
}

TEST_F(LegDynamics, KineticEnergyMatchesTheReference) {
  std::mt19937 rng(5);
  const StanceLegModel st = stance();
  StanceLegWorkspace ws;
  const Eigen::Vector3d q = random_vector<3>(rng, -1.0, 1.0);
  const Eigen::Vector3d qd = random_vector<3>(rng, -3.0, 3.0);
  EXPECT_NEAR(kinetic_energy(st, ws, q, qd),
              test::stance_energies(reference_, reference_load_, kSlope, q, qd, kG).kinetic_j,
              1e-10);
}

TEST_F(LegDynamics, ForwardAndInverseDynamicsAreConsistent) {
  std::mt19937 rng(6);
  const SwingLegModel sw = swing();
  const StanceLegModel st = stance();
  SwingLegWorkspace ws2;
  StanceLegWorkspace ws3;
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector2d q2 = random_vector<2>(rng, -2, 2), qd2 = random_vector<2>(rng, -5, 5);
    const Eigen::Vector2d tau2 = random_vector<2>(rng, -100, 100);
    const Eigen::Vector2d qdd2 = forward_dynamics(sw, ws2, q2, qd2, tau2);
    EXPECT_LT((inverse_dynamics(sw, ws2, q2, qd2, qdd2) - tau2).cwiseAbs().maxCoeff(), 1e-9);

    const Eigen::Vector3d q3 = random_vector<3>(rng, -2, 2), qd3 = random_vector<3>(rng, -5, 5);
    const Eigen::Vector3d tau3 = random_vector<3>(rng, -100, 100);
    const Eigen::Vector3d qdd3 = forward_dynamics(st, ws3, q3, qd3, tau3);
    EXPECT_LT((inverse_dynamics(st, ws3, q3, qd3, qdd3) - tau3).cwiseAbs().maxCoeff(), 1e-9);
  }
}

// Mechanical energy along 3 s of RK4 at step dt; with a constant torque the work done is
// tau . (q - q0) exactly, so E - E0 - tau . (q - q0) is pure integration error.
struct EnergyDrift {
  double max_error_j = 0.0;
  double max_kinetic_j = 0.0;
  double distance_rad = 0.0;
};

template <int N, typename Model>
EnergyDrift energy_drift(const Model& model, const Eigen::Matrix<double, N, 1>& tau,
                         PlanarChainState<N> state, double dt) {
  PlanarChainWorkspace<N> ws;
  const auto energy = [&](const PlanarChainState<N>& s) {
    return kinetic_energy(model, ws, s.position, s.velocity) + potential_energy(model, s.position);
  };
  const double e0 = energy(state);
  const Eigen::Matrix<double, N, 1> q0 = state.position;
  EnergyDrift drift;
  const int steps = static_cast<int>(std::lround(3.0 / dt));
  for (int step = 0; step < steps; ++step) {
    rk4_step(model, ws, state, tau, dt);
    const double expected = e0 + tau.dot(state.position - q0);
    drift.max_error_j = std::max(drift.max_error_j, std::abs(energy(state) - expected));
    drift.max_kinetic_j =
        std::max(drift.max_kinetic_j, kinetic_energy(model, ws, state.position, state.velocity));
  }
  drift.distance_rad = (state.position - q0).norm();
  return drift;
}

// Two criteria. (1) At the plant's 1 ms step the error stays below 0.1 % of the largest kinetic
// energy reached: a wrong C or G term breaks the energy balance by a sizeable fraction of it.
// (2) It is integration error, not a modelling error: halving dt shrinks it by at least 8x
// (RK4 is 4th order, 16x asymptotically); a model error would not shrink at all.
template <int N, typename Model>
void check_energy(const Model& model, const Eigen::Matrix<double, N, 1>& tau,
                  const PlanarChainState<N>& start) {
  const EnergyDrift coarse = energy_drift<N>(model, tau, start, 1e-3);
  const EnergyDrift fine = energy_drift<N>(model, tau, start, 5e-4);
  EXPECT_GT(coarse.distance_rad, 0.1);  // it actually moved
  EXPECT_GT(coarse.max_kinetic_j, 1.0);
  EXPECT_LT(coarse.max_error_j, 1e-3 * coarse.max_kinetic_j);
  EXPECT_LT(fine.max_error_j, coarse.max_error_j / 8.0);
}

TEST_F(LegDynamics, Rk4ConservesEnergyOfTheUnforcedSystem) {
  SwingLegState swing_state;
  swing_state.position << 1.2, 0.8;
  swing_state.velocity << 2.0, -3.0;
  check_energy<2>(swing(), Eigen::Vector2d::Zero(), swing_state);
  // The stance chain is an inverted triple pendulum: it falls over and whirls around.
  StanceLegState stance_state;
  stance_state.position << 0.2, 0.6, 0.4;
  stance_state.velocity << -0.5, 1.0, 2.0;
  check_energy<3>(stance(), Eigen::Vector3d::Zero(), stance_state);
}

TEST_F(LegDynamics, Rk4WorkEqualsEnergyChangeUnderConstantTorque) {
  SwingLegState swing_state;
  swing_state.position << 0.3, 0.2;
  check_energy<2>(swing(), Eigen::Vector2d(15.0, -5.0), swing_state);
  StanceLegState stance_state;
  stance_state.position << 0.1, 0.3, 0.2;
  check_energy<3>(stance(), Eigen::Vector3d(0.0, 10.0, -8.0), stance_state);
}

TEST_F(LegDynamics, JointSignConventions) {
  const SwingLegModel upright = make_swing_leg_model(exo_.right);
  SwingLegWorkspace ws;
  // Hanging straight: the ankle is below the hip by thigh + shank.
  const auto hanging = chain_points(upright, Eigen::Vector2d::Zero());
  EXPECT_NEAR(hanging[2].y(), -0.84, 1e-12);
  EXPECT_NEAR(hanging[2].x(), 0.0, 1e-12);
  // Hip flexion swings the knee forward; knee flexion then swings the ankle back behind it.
  const auto flexed = chain_points(upright, Eigen::Vector2d(0.5, 1.0));
  EXPECT_GT(flexed[1].x(), 0.0);
  EXPECT_LT(flexed[2].x(), flexed[1].x() + 0.42 * std::sin(0.5));
  // Gravity resists flexion of a flexed thigh: G = dV/dq > 0.
  compute_swing_dynamics(upright, ws, Eigen::Vector2d(0.5, 0.0), Eigen::Vector2d::Zero());
  EXPECT_GT(ws.gravity_torque(kSwingHip), 0.0);
  // Stance: dorsiflexion tilts the shank forward, putting the hip ahead of the ankle.
  const StanceLegModel st = make_stance_leg_model(exo_, Side::kRight);
  const auto standing = chain_points(st, Eigen::Vector3d(0.2, 0.0, 0.0));
  EXPECT_GT(standing[2].x(), 0.0);
  EXPECT_NEAR(standing[2].norm(), 0.84, 1e-12);
}

TEST_F(LegDynamics, StanceLoadAndGeneralizedForces) {
  const Eigen::Vector3d q(0.1, 0.3, 0.2);
  StanceLegWorkspace ws;
  const StanceLegModel light =
      make_stance_leg_model(exo_, Side::kRight, StanceLoad{0.5, 0.0, Eigen::Vector2d::Zero()});
  const StanceLegModel heavy = make_stance_leg_model(
      exo_, Side::kRight, half_pilot_torso_load(standard_pilot(PilotId::kB), 0.5));
  compute_stance_dynamics(light, ws, q, Eigen::Vector3d::Zero());
  const double light_ankle_gravity = ws.gravity_torque(kStanceAnkle);
  compute_stance_dynamics(heavy, ws, q, Eigen::Vector3d::Zero());
  EXPECT_GT(std::abs(ws.gravity_torque(kStanceAnkle)), std::abs(light_ankle_gravity));

  const Eigen::Vector3d force = stance_generalized_force(12.0, -7.0);
  EXPECT_EQ(force(kStanceAnkle), 0.0);
  EXPECT_EQ(force(kStanceHip), 12.0);
  EXPECT_EQ(force(kStanceKnee), -7.0);
  EXPECT_EQ(hip_knee_torque_from_stance(force), Eigen::Vector2d(12.0, -7.0));
  EXPECT_THROW(
      make_stance_leg_model(exo_, Side::kRight, StanceLoad{0.0, 0.0, Eigen::Vector2d::Zero()}),
      std::invalid_argument);
  EXPECT_THROW(
      make_stance_leg_model(exo_, Side::kRight, StanceLoad{1.5, 0.0, Eigen::Vector2d::Zero()}),
      std::invalid_argument);
}

TEST_F(LegDynamics, ModelErrorScalesTheDynamics) {
  // Masses and inertias x1.2 with unchanged geometry: M, C and G are exactly 1.2x.
  const ExoModel truth = with_inertial_error(exo_, 0.2);
  const SwingLegModel identified_model = make_swing_leg_model(exo_.left);
  const SwingLegModel true_model = make_swing_leg_model(truth.left);
  SwingLegWorkspace a, b;
  const Eigen::Vector2d q(0.7, 0.9), qd(1.0, -2.0), qdd(3.0, 4.0);
  const Eigen::Vector2d tau = inverse_dynamics(identified_model, a, q, qd, qdd);
  EXPECT_LT((inverse_dynamics(true_model, b, q, qd, qdd) - 1.2 * tau).cwiseAbs().maxCoeff(), 1e-12);
}

TEST_F(LegDynamics, PilotScalingChangesTheDynamics) {
  const ExoModel fitted = scale_to_pilot(exo_, standard_pilot(PilotId::kC));
  const SwingLegModel nominal_model = make_swing_leg_model(exo_.left);
  const SwingLegModel fitted_model = make_swing_leg_model(fitted.left);
  EXPECT_NEAR(chain_points(fitted_model, Eigen::Vector2d::Zero())[2].y(),
              -(fitted.left.thigh_length_m() + fitted.left.shank_length_m()), 1e-12);
  SwingLegWorkspace a, b;
  compute_swing_dynamics(nominal_model, a, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero());
  compute_swing_dynamics(fitted_model, b, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero());
  EXPECT_GT(b.mass_matrix(0, 0), a.mass_matrix(0, 0));  // longer leg, more inertia at the hip
}

}  // namespace
}  // namespace exo::hualex

// The one stance constraint of the controller and the plant: on HUALEX's axes the backpack keeps
// its pitch when ankle = slope + lean + knee - hip, and the map carries rates the same way.
TEST(StanceConstraint, ClosesTheChainWithTheBackpacksPitch) {
  const auto exo = exo::hualex::load_exo_model(exo::hualex::test::hualex_urdf_path());
  for (double slope : {0.0, 0.17}) {
    for (double lean : {0.0, 0.1}) {
      const auto model = exo::hualex::make_stance_leg_model(exo, exo::hualex::Side::kLeft, {}, slope);
      const auto c = exo::hualex::stance_constraint(model, lean);
      const Eigen::Vector2d z(0.4, 0.25);  // (knee, hip)
      const Eigen::Vector3d q = c.map * z + c.offset;
      EXPECT_NEAR(q(exo::hualex::kStanceAnkle), slope + lean + 0.4 - 0.25, 1e-12);
      EXPECT_DOUBLE_EQ(q(exo::hualex::kStanceKnee), 0.4);
      EXPECT_DOUBLE_EQ(q(exo::hualex::kStanceHip), 0.25);
      // The upper body's absolute angle is -lean for any (knee, hip).
      const auto& s = model.absolute_angle_map();
      const double upper = model.absolute_angle_offset_rad()(exo::hualex::kStanceHip) + s.row(exo::hualex::kStanceHip).dot(q);
      EXPECT_NEAR(upper, -lean, 1e-12);
    }
  }
}
