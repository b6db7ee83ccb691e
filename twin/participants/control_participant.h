#pragma once
// The control participant (`perch control`, design.md §6): the geometric controller of
// control/geometric_controller.h behind DDS. It answers every DroneState_ of step k on
// rt/<ns>/perch/drone_state with the RotorCommand_ of step k on rt/<ns>/perch/rotor_command.
//
// Setpoint sources:
//   goal    — fly to the episode's LandingGoal_ position (plus an offset): no policy in the set.
//   policy  — on policy ticks (k % N == 0) use the PositionSetpoint_ of step k from the policy
//             participant; between ticks hold it (thesis §6.1.3). In lockstep the controller
//             blocks until the setpoint of step k arrives; in real time it holds the newest one.
// In lockstep every state is answered in order; in real time only the newest state of a backlog
// is answered (older ones are stale by the time they are read).

#include <cstdint>
#include <optional>
#include <string>

#include <Eigen/Core>

namespace perch::twin {

class ShutdownSignal;

enum class SetpointSource { kGoal, kPolicy };

struct ControlParticipantOptions {
  std::string ns = "twin0";       ///< namespace of the twin set
  int domain_id = 0;              ///< DDS domain, 0..232
  std::string airframe = "x500";  ///< airframe and gains (control/gains/<name>.toml)
  SetpointSource source = SetpointSource::kGoal;
  int policy_period_steps = 10;  ///< N: physics steps per policy tick, ≥ 1 (policy source)
  double dt_s = 0.002;           ///< the twin's physics step, s: the controller's dt (eq. 1.19)
  bool lockstep = true;          ///< answer every state in order and wait for policy setpoints
  Eigen::Vector3d goal_offset_W = Eigen::Vector3d::Zero();  ///< goal source: p_des = goal + this, m
  double wait_timeout_s = 10.0;  ///< lockstep: give up waiting for a goal or setpoint, s (exit 2)
  /// Real time, policy setpoints (setpoint_guard.h): after this much state time without a new
  /// setpoint, fly to rest where the drone is, until a setpoint comes again, s, > 0;
  /// >= setpoint_timeout_s: no brake. (Issue 19's kill campaign: a policy killed on the final
  /// approach, its last setpoint flown on for the 0.25 s before the hold, touched the plate at
  /// 1.02–1.05 m/s.)
  double brake_after_s = 0.1;
  /// ... and after this much, or once the twin reports its safe state after the policy had flown,
  /// hold the position where the brake began, at rest, for the rest of the episode, instead of
  /// flying the last setpoint open-endedly or a resumed policy's (one that resumed after a stall,
  /// or acted from where the twin's safe descent left the drone, flew it out of bounds). s, > 0.
  double setpoint_timeout_s = 0.25;
  /// Overrides the gains' tilt limit, rad, (0, π/2): the landing task sets its own
  /// (TaskConfig::max_tilt_rad, see LandingTask's constructor).
  std::optional<double> max_tilt_rad;

  /// Throws std::invalid_argument naming the bad field and value.
  void validate() const;
};

/// Runs until a signal (exit 128+sig) or a lockstep wait times out (exit 2).
[[nodiscard]] int run_control_participant(const ControlParticipantOptions& options, ShutdownSignal& shutdown);

}  // namespace perch::twin
