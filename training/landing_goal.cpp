#include "training/landing_goal.h"

#include <algorithm>
#include <cmath>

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

}  // namespace perch::training
