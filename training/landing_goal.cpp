#include "training/landing_goal.h"

#include <algorithm>
#include <cmath>

#include "physics/rotor_model.h"

namespace perch::training {

double GoalTolerance::of_component(int i) const {
  if (i < GoalLayout::kVelocity) return position_m;
  if (i < GoalLayout::kZAxis) return velocity_mps;
  if (i < GoalLayout::kAngularVelocity) return z_axis;
  return angular_velocity_radps;
}

Goal achieved_goal(const physics::RigidBodyState& state) {
  Goal g;
  g.segment<3>(GoalLayout::kPosition) = state.p_WB_W;
  g.segment<3>(GoalLayout::kVelocity) = state.v_WB_W;
  g.segment<3>(GoalLayout::kZAxis) = state.z_B_W();
  g.segment<3>(GoalLayout::kAngularVelocity) = state.w_WB_B;
  return g;
}

Eigen::Vector4d goal_part_ratios(const Eigen::Ref<const Eigen::VectorXd>& achieved,
                                 const Eigen::Ref<const Eigen::VectorXd>& desired, const GoalTolerance& tolerance) {
  Eigen::Vector4d worst = Eigen::Vector4d::Zero();
  for (int i = 0; i < GoalLayout::kDim; ++i) {
    worst[i / 3] = std::max(worst[i / 3], std::abs(desired[i] - achieved[i]) / tolerance.of_component(i));
  }
  return worst;
}

double goal_distance_ratio(const Eigen::Ref<const Eigen::VectorXd>& achieved,
                           const Eigen::Ref<const Eigen::VectorXd>& desired, const GoalTolerance& tolerance) {
  return goal_part_ratios(achieved, desired, tolerance).maxCoeff();
}

double sparse_reward(const Eigen::Ref<const Eigen::VectorXd>& achieved,
                     const Eigen::Ref<const Eigen::VectorXd>& desired, const GoalTolerance& tolerance) {
  // eq. 6.1 per component, eq. 6.2 as their product: a single miss zeroes the reward.
  for (int i = 0; i < GoalLayout::kDim; ++i) {
    if (!(std::abs(desired[i] - achieved[i]) < tolerance.of_component(i))) return 0.0;
  }
  return 1.0;
}

double commit_drop_speed(const Eigen::Ref<const Eigen::VectorXd>& achieved,
                         const Eigen::Ref<const Eigen::VectorXd>& desired) {
  const Eigen::Vector3d dp = achieved.segment<3>(GoalLayout::kPosition) - desired.segment<3>(GoalLayout::kPosition);
  const Eigen::Vector3d n = desired.segment<3>(GoalLayout::kZAxis);
  const double gap_n = std::max(0.0, dp.dot(n));
  const double fall_m = gap_n / std::max(n.z(), 0.3);
  return std::sqrt(achieved.segment<3>(GoalLayout::kVelocity).squaredNorm() + 2.0 * physics::kGravityMps2 * fall_m);
}

}  // namespace perch::training
