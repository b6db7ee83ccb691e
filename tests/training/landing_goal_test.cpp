#include "training/landing_goal.h"

#include <cmath>

#include <gtest/gtest.h>

namespace perch::training {
namespace {

TEST(LandingGoalTest, ContractDefaultsAreTheIssueValues) {
  const GoalTolerance tol;
  EXPECT_DOUBLE_EQ(tol.position_m, 0.1);
  EXPECT_DOUBLE_EQ(tol.velocity_mps, 0.3);
  EXPECT_DOUBLE_EQ(tol.z_axis, 0.1);
  EXPECT_DOUBLE_EQ(tol.angular_velocity_radps, 0.5);
}

TEST(LandingGoalTest, AchievedGoalIsPositionVelocityZAxisOmega) {
  physics::RigidBodyState s;
  s.p_WB_W = {1, 2, 3};
  s.v_WB_W = {4, 5, 6};
  s.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()));
  s.w_WB_B = {7, 8, 9};
  const Goal g = achieved_goal(s);
  EXPECT_EQ(g.segment<3>(0), Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(g.segment<3>(3), Eigen::Vector3d(4, 5, 6));
  // Rolling +90° about x turns z_B to −y_W.
  EXPECT_NEAR(g[6], 0.0, 1e-12);
  EXPECT_NEAR(g[7], -1.0, 1e-12);
  EXPECT_NEAR(g[8], 0.0, 1e-12);
  EXPECT_EQ(g.segment<3>(9), Eigen::Vector3d(7, 8, 9));
}

// eq. 6.2 is a product: each component alone, just inside and just outside its tolerance.
TEST(LandingGoalTest, RewardIsTheProductOfEveryComponent) {
  const GoalTolerance tol;
  Goal desired;
  desired << 0, -2, 1.7, 0, 0, 0, 0, -0.38, 0.92, 0, 0, 0;
  EXPECT_EQ(sparse_reward(desired, desired, tol), 1.0);
  for (int i = 0; i < GoalLayout::kDim; ++i) {
    const double eps = tol.of_component(i);
    Goal inside = desired;
    inside[i] += 0.99 * eps;
    Goal outside = desired;
    outside[i] -= 1.01 * eps;
    EXPECT_EQ(sparse_reward(inside, desired, tol), 1.0) << "component " << i;
    EXPECT_EQ(sparse_reward(outside, desired, tol), 0.0) << "component " << i;
    EXPECT_NEAR(goal_distance_ratio(outside, desired, tol), 1.01, 1e-9) << "component " << i;
    // Only the part holding component i is off.
    Eigen::Vector4d parts = Eigen::Vector4d::Zero();
    parts[i / 3] = 1.01;
    EXPECT_TRUE(goal_part_ratios(outside, desired, tol).isApprox(parts, 1e-9)) << "component " << i;
  }
  Goal nan = desired;
  nan[4] = std::nan("");
  EXPECT_EQ(sparse_reward(nan, desired, tol), 0.0);
}

}  // namespace
}  // namespace perch::training
