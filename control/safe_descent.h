#pragma once
// The twin's safe state (design.md §6, docs/dds.md "Watchdog and safe state"): when the real-time
// watchdog finds no fresh rotor command, the twin flies itself down — a controlled descent at a
// fixed sink rate holding the horizontal position where the watchdog tripped, flown by a
// geometric controller on the nominal airframe.
//
// The law (error form, eq. 1.14–1.15, with p_hold latched at engage()):
//   e_p = (x − x_hold, y − y_hold, 0),  e_v = v − (0, 0, −v_descent),  a_des = 0, ψ_des = 0.
// z has no position term: the descent is a velocity reference.
//
// The hold (hold(), before the safe state): while the watchdog still waits for a late command
// it no longer replays the newest rotor command, torques included, open loop (that tumbled the
// drone, below); it brakes to a stop where the commands stopped:
//   e_p = p − p_hold (all three axes),  e_v = v,  a_des = 0, ψ_des = 0.
//
// Why the large-angle attitude error (GeometricControllerParams::large_angle_attitude_error):
// before the hold existed, until the watchdog tripped, the twin held the newest rotor command
// open loop for the whole command timeout. Killed while it was reversing its tilt (the braking roll of a sideways
// approach), control leaves a roll-torque command behind that spins the drone up to ≈ 19 rad/s
// and 1.9 rad tilt in 0.25 s. The rotors' torque cannot stop that spin short of ≈ π, and with
// eq. 1.18's error (size sin θ) the drone then hung near upside down with no thrust and fell
// (tests/control/safe_descent_test.cpp, the sweep over kill times). With the error of size
// 2 sin(θ/2) the restoring torque is largest there and the drone rights itself within ≈ 0.5 s.
// Near hover both errors agree to first order, so the tuned gains apply unchanged.
//
// Plain class, no middleware (style.md §2): hold() when a command is late, engage() at the
// trip, then update() every step.

#include <string>

#include <Eigen/Core>

#include "control/geometric_controller.h"
#include "physics/airframe.h"
#include "physics/rigid_body_state.h"

namespace perch::control {

struct SafeDescentParams {
  double descent_speed_mps = 0.5;  ///< sink rate of the descent, m/s, > 0 (`perch twin --safe-descent`)

  /// Throws std::invalid_argument naming the bad field and value.
  void validate(const std::string& where) const;
};

class SafeDescent {
 public:
  /// `gains`: the airframe's controller gains (control/gains/<airframe>.toml); the safe state
  /// flies them with the large-angle attitude error (see the top of this file). Throws
  /// std::invalid_argument on bad params or gains.
  SafeDescent(const physics::Airframe& nominal_airframe, GeometricControllerParams gains,
              SafeDescentParams params = {});

  /// Enters the safe state at `state`: latches the hold point (x, y) and clears the
  /// controller's history (ω_des restarts at 0, eq. 1.19).
  void engage(const physics::RigidBodyState& state);
  /// Enters the hold at `state` (top of this file): latches p_hold (x, y, z) and clears the
  /// controller's history.
  void hold(const physics::RigidBodyState& state);

  /// One step of the law engaged last, the descent or the hold (top of this file). dt: time
  /// since the last call, s. Never throws; never returns NaN rotor speeds. Before any engage()
  /// or hold() it engages the descent at `state`.
  [[nodiscard]] ControlOutput update(const physics::RigidBodyState& state, double dt);

  /// The horizontal position held, m (valid after engage() or hold()).
  [[nodiscard]] Eigen::Vector2d hold_xy_W() const { return hold_p_W_.head<2>(); }
  /// True while the hold flies (after hold(), until engage()).
  [[nodiscard]] bool holding() const { return holding_; }
  [[nodiscard]] const SafeDescentParams& params() const { return params_; }
  [[nodiscard]] const GeometricController& controller() const { return controller_; }

 private:
  SafeDescentParams params_;
  GeometricController controller_;
  // State (engage()).
  bool engaged_ = false;
  bool holding_ = false;
  Eigen::Vector3d hold_p_W_ = Eigen::Vector3d::Zero();
};

}  // namespace perch::control
