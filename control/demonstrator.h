#pragma once
// Demonstrators (thesis §4.2, §5.2; design.md §4): stable, non-optimized policies in the learning
// action space a ∈ [−1, 1]² of §6.1.3, whose episodes fill the demonstration buffer R_D. They
// steer the controller's position error toward the goal position — optionally through a random
// waypoint first — with a saturated proportional law, and ignore the goal's velocity, tilt and
// rate components (HER relabels those).
//
//   a = clip((p − target)_{y,z} · gain / s, −1, 1)   ⇒   e_p = [x, s a] = (p − target) clipped to ±s/gain
//
// so the controller flies to `target` as to a position setpoint, at most s/gain metres away.

#include <array>
#include <random>

#include <Eigen/Core>

#include "control/closed_loop.h"
#include "control/policy_action.h"
#include "physics/airframe.h"
#include "physics/rigid_body_state.h"
#include "physics/scene.h"

namespace perch::control {

struct DemonstratorParams {
  enum class Kind {
    kDirect,       ///< straight for the goal position
    kViaWaypoint,  ///< first to a random waypoint above and in front of the goal, then the goal
  };
  Kind kind = Kind::kViaWaypoint;
  /// Action per metre of distance to the target, × s (dimensionless when s = 1 m), > 0.
  /// 1: the action asks exactly for the remaining distance, saturated at s.
  double gain = 1.0;
  /// Distance to a waypoint at which the demonstrator moves on to the next target, m, > 0.
  double waypoint_reached_m = 0.15;
  /// Waypoint offset from the goal position: toward +y_W (the side the plate faces and the drone
  /// starts on) uniformly in [lo, hi], m.
  double waypoint_dy_lo_m = 0.3;
  double waypoint_dy_hi_m = 1.0;
  /// Waypoint height above the goal position, uniformly in [lo, hi], m (keeps the final leg
  /// above the forbidden sphere under the landing point).
  double waypoint_dz_lo_m = 0.3;
  double waypoint_dz_hi_m = 0.8;

  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

class Demonstrator {
 public:
  /// `action` must be the same action parameters the closed loop uses (same s).
  explicit Demonstrator(const DemonstratorParams& params, const PolicyActionParams& action = {});

  /// New episode toward `p_goal_W` (the position part g[0:3] of the goal); draws the waypoint
  /// from `rng` (consumes exactly 2 draws, y then z, for kViaWaypoint; none for kDirect).
  /// x is not steered by the action (the controller holds x_des of the action parameters)..
  void reset(const Eigen::Vector3d& p_goal_W, std::mt19937_64& rng);

  /// The action for the current state; advances past a reached waypoint. Allocation-free.
  [[nodiscard]] Eigen::Vector2d act(const physics::RigidBodyState& state);

  /// A PolicyFn bound to this demonstrator (which must outlive it).
  [[nodiscard]] PolicyFn as_policy();

  [[nodiscard]] const Eigen::Vector3d& target() const { return targets_[static_cast<std::size_t>(index_)]; }
  /// The first target: the waypoint (kViaWaypoint) or the goal itself (kDirect).
  [[nodiscard]] const Eigen::Vector3d& waypoint() const { return targets_[0]; }
  [[nodiscard]] bool on_final_leg() const { return index_ == count_ - 1; }
  [[nodiscard]] const DemonstratorParams& params() const { return params_; }

 private:
  DemonstratorParams params_;
  PolicyActionParams action_;
  std::array<Eigen::Vector3d, 2> targets_{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  int count_ = 1;
  int index_ = 0;
};

}  // namespace perch::control
