// Tests of physics/twin without contact: cross-model against an independent RK4 integration of
// eq. 1.13, hover, free fall, pure yaw, unit quaternion, command rejection, determinism and the
// cheap plate-angle change.
#include "physics/twin.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>

#include <gtest/gtest.h>

#include "physics/drag_model.h"
#include "physics/drop_scenario.h"
#include "physics/rotor_model.h"

namespace perch::physics {
namespace {

// High above the origin: nothing to touch within a few seconds.
RigidBodyState high_start() {
  RigidBodyState s;
  s.p_WB_W = Eigen::Vector3d(0.0, 0.0, 30.0);
  return s;
}

// μ with the motor lag switched off (rotor speed = command), as eq. 1.13 assumes.
DynamicsParams no_lag() {
  DynamicsParams mu;
  mu.motor_time_constant_s = 0.0;
  return mu;
}

// ---- Reference model: eq. 1.13 integrated by classic RK4, written here independently. ----
struct RefState {
  Eigen::Vector3d p, v, w;  // p, v in W; ω in B
  Eigen::Vector4d q;        // [q0, q1, q2, q3] (eq. 1.8)
};

Eigen::Matrix3d rotation_eq_1_9(const Eigen::Vector4d& q) {
  const double q0 = q[0], q1 = q[1], q2 = q[2], q3 = q[3];
  Eigen::Matrix3d R;
  R << q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3, 2 * (q1 * q2 - q0 * q3), 2 * (q1 * q3 + q0 * q2), 2 * (q1 * q2 + q0 * q3),
      q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3, 2 * (q2 * q3 - q0 * q1), 2 * (q1 * q3 - q0 * q2), 2 * (q2 * q3 + q0 * q1),
      q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3;
  return R;
}

RefState derivative(const Airframe& a, const Eigen::VectorXd& omega_rotor, const RefState& s) {
  // eq. 1.1 written out per rotor: thrust and moments in B.
  double F_u = 0.0;
  Eigen::Vector3d tau = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < a.rotors.size(); ++i) {
    const double w2 = omega_rotor[static_cast<Eigen::Index>(i)] * omega_rotor[static_cast<Eigen::Index>(i)];
    const double f = a.thrust_coefficient * w2;
    F_u += f;
    tau += a.rotors[i].p_BR_B.cross(Eigen::Vector3d(0, 0, f));
    tau.z() += a.rotors[i].yaw_sign * a.moment_coefficient * w2;
  }
  const Eigen::Matrix3d R = rotation_eq_1_9(s.q);
  // eq. 1.4–1.6: rotor force, gravity, drag.
  const Eigen::Vector3d v_B = R.transpose() * s.v;
  const Eigen::Vector3d k = 0.5 * a.air_density_kgpm3 * a.drag_area_m2.cwiseProduct(a.drag_coefficient);
  const Eigen::Vector3d F_drag_B = -k.cwiseProduct(v_B) * v_B.norm();
  const Eigen::Vector3d F =
      R * Eigen::Vector3d(0, 0, F_u) + a.mass_kg * Eigen::Vector3d(0, 0, -kGravityMps2) + R * F_drag_B;
  // eq. 1.13.
  RefState d;
  d.p = s.v;
  d.v = F / a.mass_kg;
  const Eigen::Vector3d& I = a.inertia_diag_kgm2;
  d.w = (tau - s.w.cross(I.cwiseProduct(s.w))).cwiseQuotient(I);
  // q̇ = ½ q ⊗ [0, ω] with ω in the body frame (eq. 1.12 with the body-rate convention).
  const double q0 = s.q[0], q1 = s.q[1], q2 = s.q[2], q3 = s.q[3];
  const double wx = s.w.x(), wy = s.w.y(), wz = s.w.z();
  d.q = 0.5 * Eigen::Vector4d(-q1 * wx - q2 * wy - q3 * wz, q0 * wx + q2 * wz - q3 * wy, q0 * wy - q1 * wz + q3 * wx,
                              q0 * wz + q1 * wy - q2 * wx);
  return d;
}

RefState axpy(const RefState& s, double h, const RefState& d) {
  return {s.p + h * d.p, s.v + h * d.v, s.w + h * d.w, s.q + h * d.q};
}

void rk4_step(const Airframe& a, const Eigen::VectorXd& u, double h, RefState& s) {
  const RefState k1 = derivative(a, u, s);
  const RefState k2 = derivative(a, u, axpy(s, h / 2, k1));
  const RefState k3 = derivative(a, u, axpy(s, h / 2, k2));
  const RefState k4 = derivative(a, u, axpy(s, h, k3));
  s.p += h / 6 * (k1.p + 2 * k2.p + 2 * k3.p + k4.p);
  s.v += h / 6 * (k1.v + 2 * k2.v + 2 * k3.v + k4.v);
  s.w += h / 6 * (k1.w + 2 * k2.w + 2 * k3.w + k4.w);
  s.q += h / 6 * (k1.q + 2 * k2.q + 2 * k3.q + k4.q);
  s.q.normalize();
}

// Cross-model: random piecewise-constant rotor speeds (hover ± 3 %, a new draw every 50 ms) for
// 2 s; the Bullet twin (semi-implicit Euler at 2 ms) against RK4 at 0.25 ms (≈ exact).
// Tolerance: Bullet's first-order integrator makes a position error of order ½ |a| dt t per axis
// (≈ 1 cm for |a| ≈ 5 m/s², dt = 2 ms, t = 2 s) plus the thrust-direction error from its attitude
// error; we allow 3 cm of position and 0.02 rad of attitude after 2 s, while a missing
// gyroscopic term, a wrong mixer sign or a frame mix-up gives errors of decimetres to metres.
TEST(TwinCrossModel, MatchesRk4OfEquation1_13WithinTolerance) {
  for (const char* name : {"x500", "crazyflie2"}) {
    const Airframe a = load_airframe_by_name(name);
    Twin twin(a, SceneParams{});
    RigidBodyState s0 = high_start();
    s0.w_WB_B = Eigen::Vector3d(0.3, -0.2, 0.5);  // start spinning so ω × Iω matters
    twin.reset(s0, no_lag());
    RefState ref{s0.p_WB_W, s0.v_WB_W, s0.w_WB_B, Eigen::Vector4d(1, 0, 0, 0)};

    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> jitter(0.97, 1.03);
    const double w_hover = hover_rotor_speed_radps(a);
    Eigen::VectorXd u(4);
    const int steps = 1000, hold = 25, sub = 8;
    for (int k = 0; k < steps; ++k) {
      if (k % hold == 0)
        for (int i = 0; i < 4; ++i) u[i] = w_hover * jitter(rng);
      ASSERT_EQ(twin.step(u), StepStatus::kRunning);
      for (int j = 0; j < sub; ++j) rk4_step(a, u, twin.options().dt_s / sub, ref);
    }
    const RigidBodyState& s = twin.state();
    const Eigen::Quaterniond q_ref(ref.q[0], ref.q[1], ref.q[2], ref.q[3]);
    const double pos_err = (s.p_WB_W - ref.p).norm();
    const double att_err = s.q_WB.angularDistance(q_ref);
    const double moved = (ref.p - s0.p_WB_W).norm();
    std::printf("cross-model %s: moved %.3f m, position error %.2e m, attitude error %.2e rad after 2 s\n", name, moved,
                pos_err, att_err);
    EXPECT_LT(pos_err, 0.03) << name << " (trajectory moved " << moved << " m)";
    EXPECT_LT(att_err, 0.02) << name;
    EXPECT_LT((s.w_WB_B - ref.w).norm(), 0.05) << name;
    EXPECT_GT(moved, 0.05) << name << ": the test must exercise the dynamics";
  }
}

TEST(Twin, HoverSolutionHoldsStill) {
  const Airframe a = load_airframe_by_name("x500");
  Twin twin(a, SceneParams{});
  twin.reset(high_start());
  const Eigen::VectorXd hover = Eigen::VectorXd::Constant(4, hover_rotor_speed_radps(a));
  for (int k = 0; k < 1000; ++k) ASSERT_EQ(twin.step(hover), StepStatus::kRunning);
  EXPECT_LT((twin.state().p_WB_W - high_start().p_WB_W).norm(), 1e-9);
  EXPECT_LT(twin.state().v_WB_W.norm(), 1e-9);
  EXPECT_LT(twin.state().w_WB_B.norm(), 1e-9);
}

// Free fall with rotors off and no drag: v = −g t exactly (semi-implicit Euler is exact for
// velocity under constant acceleration); z follows its discrete sum z0 − g dt² n(n+1)/2.
TEST(Twin, FreeFallAtG) {
  Airframe a = load_airframe_by_name("x500");
  a.drag_area_m2.setZero();
  Twin twin(a, SceneParams{});
  twin.reset(high_start(), {}, Eigen::VectorXd::Zero(4));
  const Eigen::VectorXd off = Eigen::VectorXd::Zero(4);
  const int n = 500;
  for (int k = 0; k < n; ++k) ASSERT_EQ(twin.step(off), StepStatus::kRunning);
  const double dt = twin.options().dt_s, t = n * dt;
  EXPECT_NEAR(twin.state().v_WB_W.z(), -kGravityMps2 * t, 1e-9);
  EXPECT_NEAR(twin.state().p_WB_W.z(), 30.0 - kGravityMps2 * dt * dt * n * (n + 1) / 2.0, 1e-9);
  EXPECT_NEAR(twin.state().p_WB_W.z(), 30.0 - 0.5 * kGravityMps2 * t * t, 0.5 * kGravityMps2 * dt * t + 1e-9);
  EXPECT_LT(twin.state().v_WB_W.head<2>().norm(), 1e-12);
}

// Speeding up the clockwise pair (x500 rotors 2 and 3, yaw_sign +1) yaws about +z only.
TEST(Twin, PureYawMomentSpinsAboutZOnly) {
  const Airframe a = load_airframe_by_name("x500");
  Twin twin(a, SceneParams{});
  twin.reset(high_start(), no_lag());
  const double w0 = hover_rotor_speed_radps(a);
  Eigen::VectorXd u(4);
  u << w0 * 0.95, w0 * 0.95, w0 * 1.05, w0 * 1.05;
  for (int k = 0; k < 500; ++k) ASSERT_EQ(twin.step(u), StepStatus::kRunning);
  const RigidBodyState& s = twin.state();
  EXPECT_GT(s.w_WB_B.z(), 0.1);
  EXPECT_LT(s.w_WB_B.head<2>().norm(), 1e-9);
  EXPECT_LT(std::acos(std::min(1.0, s.z_B_W().z())), 1e-9);
  // τ_z by eq. 1.1, integrated over 1 s: ω_z = τ_z t / I_zz.
  const double tau_z = body_wrench(mixer_matrix(a), u)[3];
  EXPECT_NEAR(s.w_WB_B.z(), tau_z * 1.0 / a.inertia_diag_kgm2.z(), 1e-6);
}

TEST(Twin, QuaternionStaysUnitUnderRandomCommands) {
  const Airframe a = load_airframe_by_name("x500");
  Twin twin(a, SceneParams{});
  twin.reset(high_start());
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> cmd(0.0, a.rotor_speed_max_radps);
  Eigen::VectorXd u(4);
  for (int k = 0; k < 5000; ++k) {
    for (int i = 0; i < 4; ++i) u[i] = cmd(rng);
    (void)twin.step(u);
    ASSERT_NEAR(twin.state().q_WB.norm(), 1.0, 1e-12) << "step " << k;
  }
}

TEST(Twin, NonFiniteOrWrongSizeCommandIsRejectedAndNothingMoves) {
  Twin twin(load_airframe_by_name("x500"), SceneParams{});
  twin.reset(high_start());
  const RigidBodyState before = twin.state();
  Eigen::VectorXd u = Eigen::VectorXd::Constant(4, 700.0);
  u[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(twin.step(u), StepStatus::kRejectedCommand);
  u[2] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(twin.step(u), StepStatus::kRejectedCommand);
  EXPECT_EQ(twin.step(Eigen::VectorXd::Constant(3, 700.0)), StepStatus::kRejectedCommand);
  EXPECT_EQ(twin.step_index(), 0u);
  EXPECT_EQ(twin.state().p_WB_W, before.p_WB_W);
  EXPECT_TRUE(twin.rotor_speeds().allFinite());
  EXPECT_EQ(twin.step(Eigen::VectorXd::Constant(4, 700.0)), StepStatus::kRunning);
}

TEST(Twin, CommandsAreClampedToTheRotorRange) {
  const Airframe a = load_airframe_by_name("x500");
  Twin twin(a, SceneParams{});
  twin.reset(high_start(), no_lag());
  (void)twin.step(Eigen::VectorXd::Constant(4, 5000.0));
  EXPECT_EQ(twin.rotor_speeds().maxCoeff(), a.rotor_speed_max_radps);
  (void)twin.step(Eigen::VectorXd::Constant(4, -10.0));
  EXPECT_EQ(twin.rotor_speeds().minCoeff(), a.rotor_speed_min_radps);
}

TEST(Twin, HeavierMuSinksAtTheExpectedRate) {
  const Airframe a = load_airframe_by_name("x500");
  Twin twin(a, SceneParams{});
  DynamicsParams mu = no_lag();
  mu.mass_scale = 1.25;
  twin.reset(high_start(), mu);
  EXPECT_DOUBLE_EQ(twin.airframe().mass_kg, 2.5);
  const Eigen::VectorXd nominal_hover = Eigen::VectorXd::Constant(4, hover_rotor_speed_radps(a));
  for (int k = 0; k < 50; ++k) ASSERT_EQ(twin.step(nominal_hover), StepStatus::kRunning);
  // a = g (1 − 1/1.25) downward; drag at these speeds is < 0.1 % of it.
  EXPECT_NEAR(twin.state().v_WB_W.z(), -kGravityMps2 * 0.2 * 0.1, 1e-3);
}

// Bit-identical trajectories: same seed, parameters and commands in two separate twins, over
// 10,000 steps including touchdown and contact on the plate; a reused twin (reset after another
// episode) reproduces them too.
void random_episode(Twin& twin, uint64_t seed, std::vector<double>& trace) {
  std::mt19937_64 rng(seed);
  RandomizationRanges ranges;
  const DynamicsParams mu = draw_dynamics(ranges, rng);
  DropSpec spec;
  spec.height_m = 0.5;
  const DropPlan plan = plan_drop(apply(twin.nominal_airframe(), mu), twin.scene(), spec);
  twin.reset(plan.s0, mu, plan.rotor_speed_radps);
  std::normal_distribution<double> noise(0.0, 5.0);
  Eigen::VectorXd u(4);
  trace.clear();
  for (int k = 0; k < 10000; ++k) {
    for (int i = 0; i < 4; ++i) u[i] = plan.rotor_speed_radps[i] + noise(rng);
    (void)twin.step(u);
    const RigidBodyState& s = twin.state();
    trace.insert(trace.end(), {s.p_WB_W.x(), s.p_WB_W.y(), s.p_WB_W.z(), s.q_WB.w(), s.q_WB.x(), s.q_WB.y(), s.q_WB.z(),
                               s.v_WB_W.x(), s.v_WB_W.y(), s.v_WB_W.z(), s.w_WB_B.x(), s.w_WB_B.y(), s.w_WB_B.z()});
  }
}

TEST(TwinDeterminism, TenThousandStepsBitIdenticalAcrossInstancesAndResets) {
  SceneParams scene;
  scene.plate_angle_rad = M_PI / 8;
  const Airframe a = load_airframe_by_name("x500");
  Twin first(a, scene), second(a, scene);
  std::vector<double> trace_a, trace_b, trace_c, other;
  random_episode(first, 11, trace_a);
  EXPECT_TRUE(first.judge().touched_down) << "the run must include contact";
  random_episode(second, 99, other);  // dirty the second twin with another episode first
  random_episode(second, 11, trace_b);
  random_episode(first, 11, trace_c);
  ASSERT_EQ(trace_a.size(), trace_b.size());
  EXPECT_EQ(std::memcmp(trace_a.data(), trace_b.data(), trace_a.size() * sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(trace_a.data(), trace_c.data(), trace_a.size() * sizeof(double)), 0);
  EXPECT_NE(trace_a, other);
}

// Changing the plate between episodes equals building a twin for that angle.
TEST(Twin, PlateAngleChangeEqualsAFreshTwin) {
  const Airframe a = load_airframe_by_name("x500");
  SceneParams scene;
  scene.plate_angle_rad = 0.1;
  Twin reused(a, scene);
  (void)run_drop(reused, DropSpec{});
  reused.set_plate_angle(M_PI / 8);
  scene.plate_angle_rad = M_PI / 8;
  Twin fresh(a, scene);
  EXPECT_LT((reused.plate().normal_W() - fresh.plate().normal_W()).norm(), 1e-15);
  const DropResult r1 = run_drop(reused, DropSpec{});
  const DropResult r2 = run_drop(fresh, DropSpec{});
  EXPECT_EQ(r1.report.outcome, Outcome::kLanded);
  EXPECT_EQ(r1.steps, r2.steps);
  EXPECT_EQ(r1.final_state.p_WB_W, r2.final_state.p_WB_W);
  EXPECT_EQ(r1.report.touchdown_speed_mps, r2.report.touchdown_speed_mps);
}

}  // namespace
}  // namespace perch::physics
