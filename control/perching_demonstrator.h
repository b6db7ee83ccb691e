#pragma once
// The perching demonstrator (thesis §6.2.2's "swing", design.md §4): a stable, non-optimized,
// hand-designed manoeuvre that reaches the full landing goal — position, zero velocity, body z
// along the plate normal, zero rate — instead of only hovering above it like Demonstrator.
//
// It plans, once per episode, a reference r(t) in the y–z plane from the hovering start to the
// goal and tracks it through the same learning action a ∈ [−1, 1]² the policy uses (§6.1.3):
//
//   r(t), t ∈ [0, T]: a 7th-order polynomial per axis with r(0) = p0, ṙ(0) = r̈(0) = r⃛(0) = 0 and
//                     r(T) = p_g, ṙ(T) = 0, r̈(T) = a_b, r⃛(T) = 0;
//   a_b = c g · n − g e_z: the braking acceleration whose thrust direction is the plate normal n
//                     (tilt θ): F = m (a_b + g e_z) = c m g · n, so at t = T the drone is at the
//                     goal, at rest, aligned with the plate, with r⃛ = 0 keeping ω ≈ 0; c > 1 puts
//                     a_b on the free side of the plate (a_b · n = (c − cos θ) g > 0), so the final
//                     approach comes from outside the plate, decelerating, and the steeper the
//                     plate the more of it is along the normal (the low feet clear the plate);
//   t > T:            r(t) = p_g + ½ a_b (t − T)² (the same braking arc, mirrored: a miss backs off).
//
// The controller's law (eq. 1.16 with v_des = 0) is F = −K_p s a − K_v v + m g e_z − F_drag, so the
// action that makes it a stiffer tracking law with feed-forward,
// F = G_p K_p (r − p) + G_v K_v (ṙ − v) + m r̈ + m g e_z − F_drag, is
//
//   a = [G_p (p − r) − (G_v K_v ṙ − (G_v − 1) K_v v + m r̈(t + lead)) / K_p] / s
//
// per axis y, z, clipped to [−1, 1], with r̈ read `lead` ahead to cover the attitude loop's lag
// and G_p, G_v > 1 because the shipped position loop (ω_n = 3 rad/s) alone lags the plan by
// ~0.1 m at the braking point. Non-optimized: T, k and the lead are
// fixed numbers, not tuned per episode; tracking errors and clipping make it miss sometimes.

#include <Eigen/Core>

#include "control/geometric_controller.h"
#include "control/policy_action.h"
#include "control/px4_controller.h"
#include "physics/rigid_body_state.h"

namespace perch::control {

struct PerchingDemonstratorParams {
  double duration_s = 2.5;            ///< T: start to goal, s, > 0
  double braking_thrust_ratio = 1.4;  ///< c: thrust at the goal = c m g, > 1 (x500: ≤ 1.74, its T/W)
  double lead_s = 0.08;               ///< feed-forward lead on r̈ (attitude lag), s, ≥ 0
  double position_gain = 2.0;         ///< G_p: position feedback × the controller's K_p, ≥ 1
  double velocity_gain = 1.5;         ///< G_v: velocity feedback × the controller's K_v, ≥ 1

  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// One axis of the reference: position, velocity, acceleration at a time.
struct ReferencePoint {
  Eigen::Vector2d p = Eigen::Vector2d::Zero();  ///< (y, z), m
  Eigen::Vector2d v = Eigen::Vector2d::Zero();  ///< m/s
  Eigen::Vector2d a = Eigen::Vector2d::Zero();  ///< m/s²
};

class PerchingDemonstrator {
 public:
  PerchingDemonstrator(const PerchingDemonstratorParams& params, const GeometricControllerParams& gains, double mass_kg,
                       const PolicyActionParams& action);
  /// The same for a vehicle whose position loop is PX4's cascade (px4_controller.h): its P
  /// position and P velocity gains make, ignoring the velocity I term, the linear law
  /// a (1 + K_d) = −K_vel K_pos e_p − K_vel v of eq. 1.16's form (K_d: the velocity D term, on the
  /// measured acceleration), i.e. K_p = m K_vel K_pos / (1 + K_d), K_v = m K_vel / (1 + K_d).
  PerchingDemonstrator(const PerchingDemonstratorParams& params, const Px4ControllerParams& px4, double mass_kg,
                       const PolicyActionParams& action);

  /// Plans a new episode from the (hovering) start position to the goal position p_goal_W with
  /// body z along n_goal_W (a unit vector in the y–z plane, n_z > 0).
  void reset(const Eigen::Vector3d& p_start_W, const Eigen::Vector3d& p_goal_W, const Eigen::Vector3d& n_goal_W);

  /// The reference at time t since reset, s.
  [[nodiscard]] ReferencePoint reference(double t_s) const;

  /// The action for `state` at time t since reset. Allocation-free.
  [[nodiscard]] Eigen::Vector2d act(const physics::RigidBodyState& state, double t_s) const;

  /// a_b of the plan (y, z), m/s².
  [[nodiscard]] const Eigen::Vector2d& braking_acceleration() const { return a_b_; }
  [[nodiscard]] const PerchingDemonstratorParams& params() const { return params_; }

 private:
  PerchingDemonstratorParams params_;
  Eigen::Vector2d k_p_, k_v_;  // y, z gains of the controller
  double mass_kg_;
  PolicyActionParams action_;
  Eigen::Vector2d p_goal_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d a_b_ = Eigen::Vector2d::Zero();
  Eigen::Matrix<double, 2, 8> coeff_ = Eigen::Matrix<double, 2, 8>::Zero();  // per axis, in τ = t / T
};

}  // namespace perch::control
