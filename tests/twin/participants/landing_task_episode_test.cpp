// The landing task's benchmark episode as the twin participant flies it: the start drawn as
// run_benchmark_episode draws it, the twin options of LandingTask's constructor, the perch commit.
#include "twin/participants/landing_task_episode.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "physics/airframe.h"
#include "training/landing_task.h"

namespace perch::twin {
namespace {

TEST(LandingTaskEpisode, StartIsTheBenchmarkEpisodesStart) {
  training::TaskConfig task;
  const std::uint64_t seed = 20260106;
  const TaskEpisodeStart start = task_episode_start(task, M_PI / 8.0, seed);

  // What run_benchmark_episode does: sample_start from mt19937_64(seed), then reset.
  training::LandingTask env(task, training::LandingTask::Mode::kBenchmark);
  std::mt19937_64 rng(seed);
  const training::EpisodeStart expected = env.sample_start(rng, M_PI / 8.0);
  env.reset(expected);
  const physics::RigidBodyState& s = env.twin().state();
  EXPECT_EQ(start.s0.p_WB_W, s.p_WB_W);
  EXPECT_EQ(start.s0.v_WB_W, s.v_WB_W);
  EXPECT_EQ(start.s0.w_WB_B, s.w_WB_B);
  EXPECT_EQ(start.s0.q_WB.coeffs(), s.q_WB.coeffs());
  EXPECT_EQ(start.goal, env.goal());
  EXPECT_EQ(start.plate_angle_rad, M_PI / 8.0);
  EXPECT_EQ(start.mu.to_vector(), physics::DynamicsParams{}.to_vector());  // nominal unless randomized
  EXPECT_EQ(start.max_physics_steps,
            static_cast<std::uint64_t>(env.max_steps()) * static_cast<std::uint64_t>(training::physics_steps_per_action(task)));

  // A drawn angle (< 0) comes from the task's range.
  const TaskEpisodeStart drawn = task_episode_start(task, -1.0, seed);
  EXPECT_GE(drawn.plate_angle_rad, task.angle_min_rad);
  EXPECT_LE(drawn.plate_angle_rad, task.angle_max_rad);
}

TEST(LandingTaskEpisode, TwinOptionsAndPeriodFollowTheTask) {
  training::TaskConfig task;
  task.physics_dt_s = 0.004;
  task.policy_rate_hz = 25.0;
  task.episode_time_s = 5.0;
  task.run_on_s = 2.0;
  task.out_of_bounds_m = 12.0;
  const physics::TwinOptions o = task_twin_options(task);
  EXPECT_EQ(o.dt_s, 0.004);
  EXPECT_EQ(o.time_limit_s, 7.0);
  EXPECT_EQ(o.judge.out_of_bounds_m, 12.0);
  EXPECT_TRUE(o.motor_idle_after_touchdown);
  EXPECT_EQ(training::physics_steps_per_action(task), 10);
}

TEST(LandingTaskEpisode, PerchCommitCutsTheMotorsAtTheGoalOnly) {
  training::TaskConfig task;
  const physics::Airframe airframe = physics::load_airframe_by_name(task.airframe);
  training::LandingTask env(task, training::LandingTask::Mode::kBenchmark);
  const double angle = M_PI / 8.0;
  const training::Goal goal = env.goal_for_angle(angle);
  physics::SceneParams scene;
  scene.plate_angle_rad = angle;
  physics::Twin twin(airframe, scene, task_twin_options(task));

  // At the goal (pose aligned with the plate, at rest) at a policy tick: committed.
  physics::RigidBodyState at_goal;
  at_goal.p_WB_W = goal.segment<3>(training::GoalLayout::kPosition);
  at_goal.q_WB = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(),
                                                    goal.segment<3>(training::GoalLayout::kZAxis));
  twin.reset(at_goal);
  PerchCommit commit(task, goal, airframe);
  EXPECT_FALSE(commit.committed());
  commit.after_step(twin);
  EXPECT_TRUE(commit.committed());
  ASSERT_EQ(commit.idle_command().size(), static_cast<Eigen::Index>(airframe.rotors.size()));
  EXPECT_EQ(commit.idle_command()[0], airframe.rotor_speed_min_radps);

  // Far from the goal: not committed. Without commit_at_goal: never. Inactive: never.
  physics::RigidBodyState away = at_goal;
  away.p_WB_W.z() += 0.5;
  twin.reset(away);
  PerchCommit far(task, goal, airframe);
  far.after_step(twin);
  EXPECT_FALSE(far.committed());
  twin.reset(at_goal);
  training::TaskConfig no_commit = task;
  no_commit.commit_at_goal = false;
  PerchCommit off(no_commit, goal, airframe);
  off.after_step(twin);
  EXPECT_FALSE(off.committed());
  PerchCommit inactive;
  inactive.after_step(twin);
  EXPECT_FALSE(inactive.committed());
}

}  // namespace
}  // namespace perch::twin
