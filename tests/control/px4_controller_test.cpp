// PX4's controller cascade flying perch's twin: hover, a 1 m step, the tilt limit, the allocation
// normalization, and bad input.
#include "control/px4_controller.h"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "control/closed_loop.h"
#include "control/step_response.h"
#include "physics/airframe.h"
#include "physics/scene.h"

namespace perch::control {
namespace {

struct Flight {
  physics::Airframe airframe = physics::load_airframe_by_name("x500_perch");
  Px4ControllerParams params;
};

// Flies a held setpoint for `seconds` through ClosedLoop (the twin at 2 ms) and calls
// `each(t, state)` after every 20 ms policy step.
template <typename Each>
void fly(const Flight& f, const physics::RigidBodyState& s0, const PositionSetpoint& sp, double seconds, Each each) {
  ClosedLoopOptions options;
  options.px4_controller = f.params;
  options.max_policy_steps = 100000;
  physics::TwinOptions twin;
  twin.time_limit_s = seconds + 1.0;
  ClosedLoop loop(f.airframe, physics::SceneParams{}, load_controller_params_by_name(f.airframe.name), options, twin);
  loop.reset(s0);
  const int steps = static_cast<int>(std::lround(seconds / loop.policy_dt_s()));
  for (int k = 0; k < steps; ++k) {
    const PolicyStepRecord r = loop.step(sp);
    ASSERT_NE(r.step_status, physics::StepStatus::kDiverged);
    each(r.time_s + loop.policy_dt_s(), r.next_state);
  }
}

// A setpoint at p, no feed-forward, yaw 0 (Eigen's {} would leave the vectors uninitialized).
PositionSetpoint at(const Eigen::Vector3d& p) {
  PositionSetpoint sp;
  sp.p_des_W = p;
  return sp;
}

physics::RigidBodyState hover_at(const Eigen::Vector3d& p) {
  physics::RigidBodyState s;
  s.p_WB_W = p;
  return s;
}

// Given the x500 at rest at its setpoint, when PX4's cascade flies it for 5 s, then it holds the
// position within 2 cm and the attitude within 1° (PX4 SITL's hover, with no EKF noise here).
TEST(Px4Controller, HoverHoldsPosition) {
  Flight f;
  const Eigen::Vector3d p(0.0, 0.0, 2.0);
  double worst_m = 0.0;
  double worst_tilt = 0.0;
  fly(f, hover_at(p), at(p), 5.0, [&](double, const physics::RigidBodyState& s) {
    worst_m = std::max(worst_m, (s.p_WB_W - p).norm());
    worst_tilt = std::max(worst_tilt, std::acos(std::clamp(s.z_B_W().z(), -1.0, 1.0)));
  });
  EXPECT_LT(worst_m, 0.02);
  EXPECT_LT(worst_tilt, 1.0 * M_PI / 180.0);
}

// Given a 1 m step in y and in z, when PX4's cascade tracks it, then it settles within 5 % (5 cm)
// in under 6 s with an overshoot under 20 %; the settling times are printed for docs/px4.md.
TEST(Px4Controller, TracksOneMetreSteps) {
  Flight f;
  const Eigen::Vector3d p0(0.0, 0.0, 2.0);
  for (int axis : {1, 2}) {
    const Eigen::Vector3d target = p0 + Eigen::Vector3d::Unit(axis);
    double settled_s = -1.0;
    double overshoot_m = 0.0;
    fly(f, hover_at(p0), at(target), 8.0, [&](double t, const physics::RigidBodyState& s) {
      const double error = target[axis] - s.p_WB_W[axis];
      overshoot_m = std::max(overshoot_m, -error);
      if (std::abs(error) > 0.05) settled_s = -1.0;
      if (std::abs(error) <= 0.05 && settled_s < 0.0) settled_s = t;
    });
    std::printf("px4 controller: 1 m step in %s settles (5 %%) after %.2f s, overshoot %.1f %%\n",
                axis == 1 ? "y" : "z", settled_s, 100.0 * overshoot_m);
    EXPECT_GT(settled_s, 0.0) << "axis " << axis;
    EXPECT_LT(settled_s, 6.0) << "axis " << axis;
    EXPECT_LT(overshoot_m, 0.2) << "axis " << axis;
  }
}

double yaw_of(const physics::RigidBodyState& s) { return control::yaw_of(s.q_WB); }

// Given a hover at yaw 0, when the yaw setpoint is +2 or −2 rad, then the vehicle turns that way
// (the sign through ENU/FLU), settles within 0.02 rad in 6 s without losing height, and the
// attitude setpoint's nose points along the commanded heading (bodyzToAttitude with yaw ≠ 0).
TEST(Px4Controller, YawTurnsTheCommandedWay) {
  Flight f;
  const Eigen::Vector3d p(0.0, 0.0, 2.0);
  for (double target : {2.0, -2.0}) {
    PositionSetpoint sp = at(p);
    sp.yaw_des = target;
    double first_move = 0.0;
    double last_yaw = 0.0;
    double worst_dz = 0.0;
    fly(f, hover_at(p), sp, 6.0, [&](double t, const physics::RigidBodyState& s) {
      if (t <= 0.3 && first_move == 0.0 && std::abs(yaw_of(s)) > 0.01) first_move = yaw_of(s);
      last_yaw = yaw_of(s);
      worst_dz = std::max(worst_dz, std::abs(s.p_WB_W.z() - p.z()));
    });
    EXPECT_GT(first_move * target, 0.0) << "turned the wrong way for " << target;
    EXPECT_NEAR(last_yaw, target, 0.02);
    EXPECT_LT(worst_dz, 0.05);
  }
  Px4Controller controller(f.airframe, f.params);
  PositionSetpoint north = at(p);
  north.yaw_des = M_PI / 2;
  const Px4ControlOutput out = controller.update(hover_at(p), north, 0.002);
  const Eigen::Vector3d nose = out.attitude_setpoint * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(nose.y(), 1.0, 1e-9);
  EXPECT_NEAR(nose.x(), 0.0, 1e-9);
}

// Given setpoints 8 m above and then 8 m below, when flown, then the climb is held to
// MPC_Z_VEL_MAX_UP and the descent to MPC_Z_VEL_MAX_DN (10 %: the PI velocity loop overshoots its
// setpoint a little, 1.61 m/s for 1.5 measured), and each ends within 0.3 m of overshoot: the
// vertical anti-windup and thrust limits let the integral recover.
TEST(Px4Controller, VerticalLimitsAndRecovery) {
  Flight f;
  const Eigen::Vector3d low(0.0, 0.0, 3.0);
  const Eigen::Vector3d high(0.0, 0.0, 11.0);
  double fastest_up = 0.0;
  double top = 0.0;
  physics::RigidBodyState end_state;
  fly(f, hover_at(low), at(high), 8.0, [&](double, const physics::RigidBodyState& s) {
    fastest_up = std::max(fastest_up, s.v_WB_W.z());
    top = std::max(top, s.p_WB_W.z());
    end_state = s;
  });
  EXPECT_LT(fastest_up, f.params.z_vel_max_up_mps * 1.1);
  EXPECT_GT(fastest_up, f.params.z_vel_max_up_mps * 0.9);
  EXPECT_LT(top - high.z(), 0.3);
  EXPECT_NEAR(end_state.p_WB_W.z(), high.z(), 0.1);
  double fastest_down = 0.0;
  double bottom = 1e9;
  fly(f, hover_at(high), at(low), 10.0, [&](double, const physics::RigidBodyState& s) {
    fastest_down = std::max(fastest_down, -s.v_WB_W.z());
    bottom = std::min(bottom, s.p_WB_W.z());
  });
  EXPECT_LT(fastest_down, f.params.z_vel_max_dn_mps * 1.1);
  EXPECT_GT(fastest_down, f.params.z_vel_max_dn_mps * 0.9);
  EXPECT_LT(low.z() - bottom, 0.3);
}

// Given a setpoint 20 m away horizontally, when PX4's cascade flies toward it, then the thrust
// never tilts past MPC_TILTMAX_AIR and the speed stays within MPC_XY_VEL_MAX (plus 10 %).
TEST(Px4Controller, RespectsTiltAndVelocityLimits) {
  Flight f;
  f.params.tilt_max_rad = 0.5;
  f.params.xy_vel_max_mps = 4.0;
  Px4Controller controller(f.airframe, f.params);
  physics::RigidBodyState s = hover_at(Eigen::Vector3d(0, 0, 5));
  const Px4ControlOutput out = controller.update(s, at(Eigen::Vector3d(20, 0, 5)), 0.002);
  const double tilt = std::acos(out.thrust_setpoint_W.normalized().z());
  EXPECT_NEAR(tilt, 0.5, 1e-9);
  EXPECT_EQ(out.status, ControllerStatus::kSaturated);
  EXPECT_NEAR(out.velocity_setpoint_W.head<2>().norm(), 4.0, 1e-9);
  double fastest = 0.0;
  fly(f, s, at(Eigen::Vector3d(20, 0, 5)), 6.0,
      [&](double, const physics::RigidBodyState& st) { fastest = std::max(fastest, st.v_WB_W.head<2>().norm()); });
  EXPECT_LT(fastest, 4.4);
  EXPECT_GT(fastest, 3.0);
}

// Given the x500's rotor geometry, when PX4's allocation normalization is applied, then one unit
// of roll torque is 2√2 · 0.174 m · f_max (each rotor at ±√½ of its range), one unit of yaw is
// every rotor at full differential (4 k_m ω_max²), and hover thrust is m g / (4 f_max).
TEST(Px4Controller, AllocationNormalizationMatchesPx4) {
  Flight f;
  Px4Controller controller(f.airframe, f.params);
  const double w2 = f.airframe.rotor_speed_max_radps * f.airframe.rotor_speed_max_radps;
  const double f_max = f.airframe.thrust_coefficient * w2;
  EXPECT_NEAR(controller.torque_scale_Nm().x(), 2.0 * std::sqrt(2.0) * 0.174 * f_max, 1e-9);
  EXPECT_NEAR(controller.torque_scale_Nm().y(), 2.0 * std::sqrt(2.0) * 0.174 * f_max, 1e-9);
  EXPECT_NEAR(controller.torque_scale_Nm().z(), 4.0 * f.airframe.moment_coefficient * w2, 1e-12);
  EXPECT_NEAR(controller.max_thrust_N(), 4.0 * f_max, 1e-9);
  EXPECT_NEAR(controller.hover_thrust(), f.airframe.mass_kg * 9.80665 / (4.0 * f_max), 1e-12);
}

// Given a NaN setpoint or state, when the cascade runs, then it says so and commands finite
// hover-thrust rotor speeds; bad parameters are refused with their PX4 name.
TEST(Px4Controller, RejectsBadInput) {
  Flight f;
  Px4Controller controller(f.airframe, f.params);
  const physics::RigidBodyState s = hover_at(Eigen::Vector3d(0, 0, 2));
  const PositionSetpoint bad = at(Eigen::Vector3d(NAN, 0, 2));
  Px4ControlOutput out = controller.update(s, bad, 0.002);
  EXPECT_EQ(out.status, ControllerStatus::kInvalidSetpoint);
  EXPECT_TRUE(out.rotor_speed_radps.allFinite());
  physics::RigidBodyState nan_state = s;
  nan_state.v_WB_W.x() = NAN;
  out = controller.update(nan_state, at(Eigen::Vector3d(0, 0, 2)), 0.002);
  EXPECT_EQ(out.status, ControllerStatus::kInvalidState);
  EXPECT_TRUE(out.rotor_speed_radps.allFinite());
  // A finite setpoint that overflows the loops: hover, and the next sane setpoint flies normally.
  PositionSetpoint absurd = at(Eigen::Vector3d(0, 0, 2));
  absurd.v_des_W = Eigen::Vector3d(1e308, 1e308, 0.0);
  out = controller.update(s, absurd, 0.002);
  EXPECT_EQ(out.status, ControllerStatus::kInvalidSetpoint);
  EXPECT_TRUE(out.rotor_speed_radps.allFinite());
  out = controller.update(s, at(Eigen::Vector3d(0, 0, 2)), 0.002);
  EXPECT_EQ(out.status, ControllerStatus::kOk) << to_string(out.status);
  EXPECT_TRUE(out.thrust_setpoint_W.allFinite());

  Px4ControllerParams p;
  p.tilt_max_rad = 2.0;
  try {
    p.validate();
    FAIL() << "tilt 2 rad accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("MPC_TILTMAX_AIR"), std::string::npos) << e.what();
  }
  p = Px4ControllerParams{};
  p.rate_k.y() = 0.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace perch::control
