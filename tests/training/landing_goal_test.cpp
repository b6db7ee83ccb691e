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

// commit_drop_speed: free fall from the achieved velocity through the vertical gap d_n / n_z.
TEST(LandingGoalTest, CommitDropSpeedIsAFreeFallThroughTheVerticalGap) {
  const double g = 9.80665;
  for (double angle : {0.0, M_PI / 8, M_PI / 4}) {
    Goal desired = Goal::Zero();
    desired.segment<3>(GoalLayout::kPosition) = Eigen::Vector3d(0.0, -2.0, 1.7);
    const Eigen::Vector3d n(0.0, -std::sin(angle), std::cos(angle));
    desired.segment<3>(GoalLayout::kZAxis) = n;
    Goal achieved = desired;
    EXPECT_DOUBLE_EQ(commit_drop_speed(achieved, desired), 0.0) << angle;
    // 5 cm off the plate along its normal, sinking at 0.2 m/s: the fall is 0.05 / cos(angle).
    achieved.segment<3>(GoalLayout::kPosition) += 0.05 * n;
    achieved[GoalLayout::kVelocity + 2] = -0.2;
    EXPECT_NEAR(commit_drop_speed(achieved, desired), std::sqrt(0.04 + 2 * g * 0.05 / std::cos(angle)), 1e-12) << angle;
    // An offset along the plate closes no gap; below the landing point there is no fall left.
    Goal along = desired;
    along.segment<3>(GoalLayout::kPosition) += Eigen::Vector3d(0.08, 0.0, 0.0);
    EXPECT_DOUBLE_EQ(commit_drop_speed(along, desired), 0.0) << angle;
    Goal below = desired;
    below.segment<3>(GoalLayout::kPosition) -= 0.02 * n;
    below[GoalLayout::kVelocity] = 0.3;
    EXPECT_DOUBLE_EQ(commit_drop_speed(below, desired), 0.3) << angle;
  }
}

}  // namespace
}  // namespace perch::training
