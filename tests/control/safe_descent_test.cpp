// The twin's safe state (control/safe_descent.h) flown offline, without DDS: the flight of
// tests/twin/participants/realtime_watchdog_test.cpp (x500, start at rest at (0, 0, 6), control flying to the
// landing point + (0, 0, 4)), control killed at t_kill, the newest command held open loop for the
// watchdog's command timeout (as run_realtime() did before the hold), or for 20 ms and then the
// hold (as it does now), then the safe state. Swept over t_kill.
#include "control/safe_descent.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "physics/airframe.h"
#include "physics/scene.h"
#include "physics/twin.h"

namespace perch::control {
namespace {

constexpr double kDtS = 0.002;             // the twin's physics step, s
constexpr double kDescentMps = 0.5;        // perch twin --safe-descent default
constexpr double kCommandTimeoutS = 0.25;  // realtime_watchdog_test's --command-timeout
constexpr double kCheckAfterS = 1.5;       // realtime_watchdog_test checks 1.5 s into the safe state

double tilt_rad(const physics::RigidBodyState& s) { return std::acos(std::clamp(s.z_B_W().z(), -1.0, 1.0)); }

struct Flight {
  bool ended = false;  // the judge decided (contact with anything) in the safe state
  physics::Outcome outcome = physics::Outcome::kInFlight;
  physics::RigidBodyState at_trip;   // state when the safe state engaged
  physics::RigidBodyState at_check;  // kCheckAfterS later
  Eigen::Vector2d hold_xy_W = Eigen::Vector2d::Zero();
  double min_z_m = 1e9;  // lowest altitude in the safe state
  // Largest drop below the intended path after the kill: the altitude at the kill, then from the
  // trip on sinking at the descent speed.
  double height_loss_m = 0.0;
  double max_tilt_rad = 0.0;  // largest tilt after the kill
};

constexpr double kReplay = -1.0;  // fly()'s hold_after_s: the newest command replayed for the whole window

// Control flies to the goal until t_kill; the newest command is held for hold_s (the watchdog
// window) — replayed open loop (hold_after_s = kReplay) or for hold_after_s and then the hold
// law (SafeDescent::hold) — then the safe state flies for kCheckAfterS.
Flight fly(double t_kill_s, double hold_s, bool large_angle_attitude_error, double hold_after_s = kReplay) {
  const physics::Airframe airframe = physics::load_airframe_by_name("x500");
  const GeometricControllerParams gains = load_controller_params_by_name("x500");
  physics::TwinOptions options;
  options.time_limit_s = 60.0;
  physics::Twin twin(airframe, physics::SceneParams{}, options);
  // The self-driven episode's goal as physics::landing_point_W() computes it (feet on the plate
  // centre, z_B along its normal), plus control's --goal-offset 0,0,4.
  double clearance_m = 0.0;
  for (const auto& foot : twin.nominal_airframe().feet) {
    clearance_m = std::max(clearance_m, -foot.p_BF_B.z() + foot.radius_m);
  }
  const physics::PlateFrame plate = twin.plate();
  PositionSetpoint goal;
  goal.p_des_W = plate.p_WP_W + plate.R_WP.col(2) * clearance_m + Eigen::Vector3d(0.0, 0.0, 4.0);

  physics::RigidBodyState s0;
  s0.p_WB_W = Eigen::Vector3d(0.0, 0.0, 6.0);
  twin.reset(s0);
  GeometricController control(airframe, gains);
  SafeDescent safe(twin.nominal_airframe(), gains, SafeDescentParams{kDescentMps});
  // The law before the fix: the same descent written out, flown with eq. 1.18's attitude error.
  GeometricController old_safe(twin.nominal_airframe(), gains);

  const auto k_kill = static_cast<long>(std::lround(t_kill_s / kDtS));
  const auto k_trip = k_kill + static_cast<long>(std::lround(hold_s / kDtS));
  const auto k_end = k_trip + static_cast<long>(std::lround(kCheckAfterS / kDtS));
  const long k_hold = hold_after_s < 0.0 ? k_trip : k_kill + static_cast<long>(std::lround(hold_after_s / kDtS));
  Flight f;
  Eigen::VectorXd command = twin.rotor_speeds();
  double z_kill = 0.0;
  for (long k = 0; k < k_end; ++k) {
    const physics::RigidBodyState& s = twin.state();
    if (k == k_kill) z_kill = s.p_WB_W.z();
    if (k >= k_kill) {
      const double z_ref = z_kill - kDescentMps * kDtS * static_cast<double>(std::max(0L, k - k_trip));
      f.height_loss_m = std::max(f.height_loss_m, z_ref - s.p_WB_W.z());
      f.max_tilt_rad = std::max(f.max_tilt_rad, tilt_rad(s));
    }
    if (k < k_kill) {
      command = control.update(s, goal, kDtS).rotor_speed_radps;
    } else if (k >= k_hold && k < k_trip) {
      if (k == k_hold) safe.hold(s);
      command = safe.update(s, kDtS).rotor_speed_radps;
    } else if (k >= k_trip) {
      if (k == k_trip) {
        f.at_trip = s;
        safe.engage(s);
        old_safe.reset();
        f.hold_xy_W = safe.hold_xy_W();
      }
      f.min_z_m = std::min(f.min_z_m, s.p_WB_W.z());
      if (large_angle_attitude_error) {
        command = safe.update(s, kDtS).rotor_speed_radps;
      } else {
        ErrorSetpoint e;  // the descent law of safe_descent.h, written out
        e.e_p_W = Eigen::Vector3d(s.p_WB_W.x() - f.hold_xy_W.x(), s.p_WB_W.y() - f.hold_xy_W.y(), 0.0);
        e.e_v_W = s.v_WB_W - Eigen::Vector3d(0.0, 0.0, -kDescentMps);
        command = old_safe.update(s, e, kDtS).rotor_speed_radps;
      }
    }  // else: the watchdog window, the newest command held
    if (twin.step(command) != physics::StepStatus::kRunning) {
      f.ended = k >= k_trip;
      f.outcome = twin.judge().outcome;
      break;
    }
  }
  f.at_check = twin.state();
  return f;
}

std::string describe(double t_kill_s, const Flight& f) {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "t_kill %.2f s: at the trip tilt %.2f rad, |w| %.1f rad/s, v_y %.2f m/s; %s; "
                "after %.1f s v_z %.2f m/s, tilt %.2f rad, min z %.2f m",
                t_kill_s, tilt_rad(f.at_trip), f.at_trip.w_WB_B.norm(), f.at_trip.v_WB_W.y(),
                f.ended ? physics::to_string(f.outcome) : "in flight", kCheckAfterS, f.at_check.v_WB_W.z(),
                tilt_rad(f.at_check), f.min_z_m);
  return buf;
}

// Given control killed anywhere in its first 1.2 s of flight and its last command held for the
// command timeout, when the safe state flies, then 1.5 s later the drone is still airborne, level
// and sinking at 0.5 ± 0.2 m/s near the hold point — even where the held command tumbled it
// (t_kill ≈ 0.41–0.51 s: the braking roll reversal, up to ≈ 19 rad/s and 1.9 rad at the trip).
TEST(SafeDescent, SettlesAfterTheWatchdogWindowAtEveryKillTime) {
  int tumbled = 0;
  for (int ms = 300; ms <= 1200; ms += 10) {
    const double t_kill_s = ms * 1e-3;
    const Flight f = fly(t_kill_s, kCommandTimeoutS, /*large_angle_attitude_error=*/true);
    const std::string what = describe(t_kill_s, f);
    tumbled += tilt_rad(f.at_trip) > M_PI / 2 ? 1 : 0;
    EXPECT_FALSE(f.ended) << what;
    EXPECT_NEAR(f.at_check.v_WB_W.z(), -kDescentMps, 0.2) << what;
    EXPECT_LT(tilt_rad(f.at_check), 0.3) << what;
    EXPECT_LT((f.at_check.p_WB_W.head<2>() - f.hold_xy_W).norm(), 1.0) << what;
  }
  // The sweep covers the failure: some trips start past 90° of tilt.
  EXPECT_GT(tumbled, 0);
}

// Given the same flights switched to the safe state at t_kill directly (no held command), then
// the descent settles as well: the safe law itself is sound from any point of the manoeuvre.
TEST(SafeDescent, SettlesWhenSwitchedDirectly) {
  for (int ms = 300; ms <= 1200; ms += 10) {
    const double t_kill_s = ms * 1e-3;
    const Flight f = fly(t_kill_s, 0.0, /*large_angle_attitude_error=*/true);
    const std::string what = describe(t_kill_s, f);
    EXPECT_FALSE(f.ended) << what;
    EXPECT_NEAR(f.at_check.v_WB_W.z(), -kDescentMps, 0.2) << what;
    EXPECT_LT(tilt_rad(f.at_check), 0.3) << what;
  }
}

// The field failure, reproduced: with eq. 1.18's attitude error (size sin θ) the drone tumbled
// by the held command stalls near upside down without thrust and hits the ground from 6 m
// ("crashed (first contact by the frame, not the feet)"; the twin log's hold point y = −0.80 m).
TEST(SafeDescent, Eq118AttitudeErrorCrashesAfterTheTumble) {
  const Flight f = fly(0.43, kCommandTimeoutS, /*large_angle_attitude_error=*/false);
  EXPECT_NEAR(f.hold_xy_W.y(), -0.80, 0.05) << describe(0.43, f);
  EXPECT_TRUE(f.ended) << describe(0.43, f);
  EXPECT_EQ(f.outcome, physics::Outcome::kCrashed) << describe(0.43, f);
}

// Issue 19's safer hold, on the sweep above: with the newest command replayed for the whole
// 0.25 s window, the tumble drops the drone up to ≈ 3.1 m below its path; with the hold flying
// from 20 ms after the kill (perch twin --hold-after default), a few centimetres at every kill
// time, the tilt never beyond the flight's own, and the descent still settles.
TEST(SafeDescent, TheHoldBeforeTheTripKeepsTheDropSmallAtEveryKillTime) {
  constexpr double kHoldAfterS = 0.02;
  double worst_replayed = 0.0, worst_held = 0.0, worst_held_tilt = 0.0;
  for (int ms = 300; ms <= 1200; ms += 10) {
    const double t_kill_s = ms * 1e-3;
    const Flight replayed = fly(t_kill_s, kCommandTimeoutS, true, kReplay);
    const Flight held = fly(t_kill_s, kCommandTimeoutS, true, kHoldAfterS);
    const std::string what = describe(t_kill_s, held);
    worst_replayed = std::max(worst_replayed, replayed.height_loss_m);
    worst_held = std::max(worst_held, held.height_loss_m);
    worst_held_tilt = std::max(worst_held_tilt, held.max_tilt_rad);
    EXPECT_FALSE(held.ended) << what;
    EXPECT_NEAR(held.at_check.v_WB_W.z(), -kDescentMps, 0.2) << what;
    EXPECT_LT(tilt_rad(held.at_check), 0.3) << what;
  }
  std::printf("worst drop below the path over kill times 0.3-1.2 s: replayed %.2f m, held %.2f m (tilt %.2f rad)\n",
              worst_replayed, worst_held, worst_held_tilt);
  EXPECT_GT(worst_replayed, 2.0);  // the failure is in the sweep
  EXPECT_LT(worst_held, 0.2);  // issue 19 asks < 0.5 m; 0.04 m measured
  EXPECT_LT(worst_held_tilt, 0.7);  // the flight's own tilt limit (0.6 rad) plus its overshoot
}

// Given a drone moving at 2 m/s sideways and sinking, when the hold engages, then it brakes to a
// stop near where it engaged and stays there.
TEST(SafeDescent, HoldBrakesToAStopWhereItEngaged) {
  const physics::Airframe airframe = physics::load_airframe_by_name("x500");
  physics::Twin twin(airframe, physics::SceneParams{}, physics::TwinOptions{});
  physics::RigidBodyState s0;
  s0.p_WB_W = Eigen::Vector3d(0.0, 0.0, 6.0);
  s0.v_WB_W = Eigen::Vector3d(0.0, 2.0, -0.5);
  twin.reset(s0);
  SafeDescent safe(twin.nominal_airframe(), load_controller_params_by_name("x500"), SafeDescentParams{kDescentMps});
  safe.hold(twin.state());
  EXPECT_TRUE(safe.holding());
  for (int k = 0; k < static_cast<int>(3.0 / kDtS); ++k) {
    ASSERT_EQ(twin.step(safe.update(twin.state(), kDtS).rotor_speed_radps), physics::StepStatus::kRunning);
  }
  EXPECT_LT((twin.state().p_WB_W - s0.p_WB_W).norm(), 0.05) << twin.state().p_WB_W.transpose();
  EXPECT_LT(twin.state().v_WB_W.norm(), 0.05) << twin.state().v_WB_W.transpose();
  // engage() ends the hold: the descent sinks.
  safe.engage(twin.state());
  EXPECT_FALSE(safe.holding());
  for (int k = 0; k < static_cast<int>(2.0 / kDtS); ++k) {
    ASSERT_EQ(twin.step(safe.update(twin.state(), kDtS).rotor_speed_radps), physics::StepStatus::kRunning);
  }
  EXPECT_NEAR(twin.state().v_WB_W.z(), -kDescentMps, 0.1);
}

TEST(SafeDescent, RejectsANonPositiveDescentSpeed) {
  const physics::Airframe airframe = physics::load_airframe_by_name("x500");
  EXPECT_THROW(SafeDescent(airframe, load_controller_params_by_name("x500"), SafeDescentParams{0.0}),
               std::invalid_argument);
}

}  // namespace
}  // namespace perch::control
