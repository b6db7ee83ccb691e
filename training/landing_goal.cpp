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

double goal_distance_ratio(const Eigen::Ref<const Eigen::VectorXd>& achieved,
                           const Eigen::Ref<const Eigen::VectorXd>& desired,
                           const GoalTolerance& tolerance) {
  double worst = 0.0;
  for (int i = 0; i < GoalLayout::kDim; ++i) {
    worst = std::max(worst, std::abs(desired[i] - achieved[i]) / tolerance.of_component(i));
  }
  return worst;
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
