#pragma once
// The learning action of thesis §6.1.3: the policy steers the PD controller through its position
// error in the y–z plane only,
//   a ∈ [−1, 1]²  →  e_p = [x − x_des, s·a0, s·a1],   e_v = ṙ  (ṙ_des = 0),
// with x_des = 0 (the controller holds the landing plane) and a documented scale s.
//
// Two equivalent forms of the same command:
//   - error form (ErrorSetpoint), the thesis' definition;
//   - position form (PositionSetpoint: p_des = p − e_p, v_des = 0), the one that travels over DDS
//     and that the controller holds between policy ticks.
// The in-process rollout (closed_loop.h) also goes through the position form, so an episode run
// in-process and one run over DDS see the same numbers bit for bit.

#include <Eigen/Core>

#include "control/geometric_controller.h"
#include "physics/rigid_body_state.h"

namespace perch::control {

struct PolicyActionParams {
  /// s: metres of position error per unit action, > 0. 1 m: a full action asks for a 1 m error,
  /// which the x500 gains turn into about K_p·1 m ≈ 18 N sideways (≈ 0.9 g, capped by max tilt).
  double scale_m = 1.0;
  /// x the controller holds, m (thesis: x = 0, the landing plane).
  double x_des_m = 0.0;
  /// Heading held during the episode, rad.
  double yaw_des_rad = 0.0;
};

/// Clips each component to [−1, 1] (±∞ included); NaN becomes 0 (no error → hold position).
[[nodiscard]] Eigen::Vector2d clip_action(const Eigen::Vector2d& a);

/// Error form of a (clipped) action at the given state.
[[nodiscard]] ErrorSetpoint action_to_error(const Eigen::Vector2d& a, const physics::RigidBodyState& state,
                                            const PolicyActionParams& params);

/// Position form of a (clipped) action at the given state: p_des = p − e_p, v_des = 0, a_des = 0.
[[nodiscard]] PositionSetpoint action_to_setpoint(const Eigen::Vector2d& a, const physics::RigidBodyState& state,
                                                  const PolicyActionParams& params);

/// Inverse of action_to_setpoint at the same state: a = (p − p_des)_{y,z} / s. Equal to the
/// clipped action up to the rounding of p − (p − s a) (a few ulp of |p|/s).
[[nodiscard]] Eigen::Vector2d setpoint_to_action(const PositionSetpoint& setpoint, const physics::RigidBodyState& state,
                                                 const PolicyActionParams& params);

/// Throws std::invalid_argument naming the bad field.
void validate(const PolicyActionParams& params);

}  // namespace perch::control
