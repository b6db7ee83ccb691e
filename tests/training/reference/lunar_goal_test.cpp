// The goal-conditioned LunarLander (thesis §6.1.2): goals in the scaled units and box, the
// sparse reward of eq. 6.1 per measure, the goal-error observation under a relabelled goal, and a
// demonstrator that reaches some goals but not all (non-optimized).
#include "training/reference/lunar_goal.h"

#include <gtest/gtest.h>

#include "training/return_evaluation.h"

namespace perch::training::reference {
namespace {

TEST(LunarGoal, GoalsAreHoversInTheBox) {
  LunarGoal env;
  std::mt19937_64 rng(1);
  const Eigen::VectorXd lo = LunarGoal::scaled_goal((Eigen::VectorXd(6) << 6.0, 7.5, 0, 0, 0, 0).finished());
  const Eigen::VectorXd hi = LunarGoal::scaled_goal((Eigen::VectorXd(6) << 14.0, 11.5, 0, 0, 0, 0).finished());
  for (int i = 0; i < 100; ++i) {
    const EpisodeStart s = env.sample_start(rng, -1.0);
    ASSERT_EQ(s.goal.size(), 6);
    EXPECT_GE(s.goal[0], lo[0]);
    EXPECT_LE(s.goal[0], hi[0]);
    EXPECT_GE(s.goal[1], lo[1]);
    EXPECT_LE(s.goal[1], hi[1]);
    EXPECT_EQ(s.goal.tail<4>().norm(), 0.0);
  }
}

TEST(LunarGoal, RewardNeedsEveryMeasureWithinItsTolerance) {
  LunarGoal env;
  const GoalTaskSpec& spec = env.spec();
  const Eigen::VectorXd g = LunarGoal::scaled_goal((Eigen::VectorXd(6) << 10.0, 9.0, 0, 0, 0, 0).finished());
  // Tolerances (SI): 0.5 m, 0.5 m/s, 0.2 rad, 0.5 rad/s. Each measure just inside, then just outside.
  const double inside[6] = {0.45, 0.45, 0.45, 0.45, 0.18, 0.45}, outside[6] = {0.55, 0.55, 0.55, 0.55, 0.22, 0.55};
  Eigen::VectorXd si(6);
  si << 10.0, 9.0, 0, 0, 0, 0;
  EXPECT_EQ(spec.reward(LunarGoal::scaled_goal(si), g), 1.0);
  for (int k = 0; k < 6; ++k) {
    Eigen::VectorXd a = si, b = si;
    a[k] += inside[k];
    b[k] -= outside[k];
    EXPECT_EQ(spec.reward(LunarGoal::scaled_goal(a), g), 1.0) << "measure " << k;
    EXPECT_EQ(spec.reward(LunarGoal::scaled_goal(b), g), 0.0) << "measure " << k;
  }
}

TEST(LunarGoal, ObservationCarriesTheGoalErrorOfAnyGoal) {
  LunarGoal env;
  std::mt19937_64 rng(2);
  const EpisodeStart s = env.sample_start(rng, -1.0);
  env.reset(s);
  Eigen::VectorXd obs(LunarGoal::kObsDim);
  const Eigen::VectorXd other = Eigen::VectorXd::Constant(6, 0.25);
  env.spec().observe(env.features(), other, obs);
  EXPECT_TRUE(obs.head<8>().isApprox(LunarLander::observation(env.features())));
  EXPECT_TRUE(obs.tail<6>().isApprox(env.achieved_goal() - other));
}

TEST(LunarGoal, TheDemonstratorReachesSomeGoalsNotAll) {
  // Non-optimized: it flies stably toward the goal, and its tolerance box catches it in part of
  // the flights only (docs/rl-reference.md).
  const ReturnStats r = evaluate_returns([] { return std::make_unique<LunarGoal>(); }, nullptr, 60, 40, 2);
  std::printf("demonstrator: goal rate %.2f, %.0f steps per episode\n", r.goal_rate, r.mean_length);
  EXPECT_GT(r.goal_rate, 0.3);
  EXPECT_LT(r.goal_rate, 1.0);
}

TEST(LunarGoal, BadParamsAndStartsAreRefusedByName) {
  EXPECT_THROW(LunarGoal(LunarGoalParams{.goal_y_max_m = 20.0}), std::invalid_argument);
  EXPECT_THROW(LunarGoal(LunarGoalParams{.position_tolerance_m = 0.0}), std::invalid_argument);
  LunarGoal env;
  std::mt19937_64 rng(3);
  EpisodeStart s = env.sample_start(rng, -1.0);
  s.goal = Eigen::VectorXd::Zero(2);
  EXPECT_THROW(env.reset(s), std::invalid_argument);
}

}  // namespace
}  // namespace perch::training::reference
