#pragma once
// The goal space of the landing task (thesis §6.1.3, design.md §5) and the sparse product reward
// of eq. 6.1–6.2. The tolerances ε_k are the evaluation contract (design.md §8): they live here,
// in GoalTolerance's defaults, and nowhere else.

#include <Eigen/Core>

#include "physics/rigid_body_state.h"

namespace perch::training {

/// Goal layout g = [p (3), ṗ (3), z-axis (3), ω (3)] (thesis §6.1.3, footnote 5).
struct GoalLayout {
  static constexpr int kPosition = 0;         ///< p_WB_W, m (world frame)
  static constexpr int kVelocity = 3;         ///< v_WB_W, m/s (world frame)
  static constexpr int kZAxis = 6;            ///< z_B expressed in W, unit vector
  static constexpr int kAngularVelocity = 9;  ///< w_WB_B, rad/s (body frame, "local" in the thesis)
  static constexpr int kDim = 12;
};

using Goal = Eigen::Matrix<double, GoalLayout::kDim, 1>;

/// Per-component tolerances ε_k of eq. 6.1. The defaults are the evaluation contract: never
/// loosen them to make a number look better (design.md §8).
struct GoalTolerance {
  double position_m = 0.1;              ///< |p_g − p| per axis, m
  double velocity_mps = 0.3;            ///< |ṗ_g − ṗ| per axis, m/s
  double z_axis = 0.1;                  ///< |z_g − z_B| per component, dimensionless
  double angular_velocity_radps = 0.5;  ///< |ω_g − ω| per axis, rad/s

  /// The tolerance of goal component i (0 ≤ i < 12).
  [[nodiscard]] double of_component(int i) const;
};

/// Achieved goal of a state: [p, ṗ, z_B, ω] (thesis §6.1.3).
[[nodiscard]] Goal achieved_goal(const physics::RigidBodyState& state);

/// eq. 6.1–6.2: 1 when every component is strictly within its tolerance, else 0. Inputs of any
/// 12-vector expression (columns of a buffer matrix included).
[[nodiscard]] double sparse_reward(const Eigen::Ref<const Eigen::VectorXd>& achieved,
                                   const Eigen::Ref<const Eigen::VectorXd>& desired, const GoalTolerance& tolerance);

/// Per goal part (position, velocity, z-axis, ω: GoalLayout order), the largest ratio
/// |k_g − k| / ε_k over its three components. For diagnostics (which tolerance an episode missed).
[[nodiscard]] Eigen::Vector4d goal_part_ratios(const Eigen::Ref<const Eigen::VectorXd>& achieved,
                                               const Eigen::Ref<const Eigen::VectorXd>& desired,
                                               const GoalTolerance& tolerance);

/// Largest ratio |k_g − k| / ε_k over the components (the max of goal_part_ratios): < 1 exactly
/// when sparse_reward is 1. For diagnostics (how far from the goal an episode got).
[[nodiscard]] double goal_distance_ratio(const Eigen::Ref<const Eigen::VectorXd>& achieved,
                                         const Eigen::Ref<const Eigen::VectorXd>& desired,
                                         const GoalTolerance& tolerance);

/// The speed at which the perch commit's idle drop would meet the plate from `achieved`, towards
/// `desired` (a learning criterion, TaskConfig::commit_drop_speed_mps): free fall from the achieved
/// velocity v through the vertical gap between the body and its landing point,
///   v_td = sqrt(|v|² + 2 g d_n / n_z)  (g = physics::kGravityMps2),   d_n = max(0, (p − p_g) · z_g),   n_z =
///   max(z_g,z, 0.3),
/// where z_g is the goal's z-axis (the plate normal) and d_n the normal gap, which a vertical fall
/// closes after d_n / n_z. An upper bound, and a close one: the thrust decaying through the motor
/// lag pushes away from the plate, so the twin's touchdown is 5-20 % slower
/// (LandingTaskTest.CommitDropSpeedBoundsTheCommitsTouchdown). Inputs of any 12-vector expression.
[[nodiscard]] double commit_drop_speed(const Eigen::Ref<const Eigen::VectorXd>& achieved,
                                       const Eigen::Ref<const Eigen::VectorXd>& desired);

}  // namespace perch::training
