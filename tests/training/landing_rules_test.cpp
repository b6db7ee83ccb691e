// The landing task's rules (training/landing_rules.h), which LandingTask and the DDS participants
// share: the benchmark start as run_benchmark_episode draws it, the twin options, the goal, the
// observation, the learning-terminal test, the perch commit and the learning end.
#include "training/landing_rules.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "physics/airframe.h"
#include "training/landing_task.h"

namespace perch::training {
namespace {

TEST(LandingRules, StartIsTheBenchmarkEpisodesStart) {
  TaskConfig task;
  const std::uint64_t seed = 20260106;
  const TaskEpisodeStart start = benchmark_episode_start(task, M_PI / 8.0, seed);

  // What run_benchmark_episode does: sample_start from mt19937_64(seed), then reset.
  LandingTask env(task, LandingTask::Mode::kBenchmark);
  std::mt19937_64 rng(seed);
  const EpisodeStart expected = env.sample_start(rng, M_PI / 8.0);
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
            static_cast<std::uint64_t>(env.max_steps()) * static_cast<std::uint64_t>(physics_steps_per_action(task)));

  // A drawn angle (< 0) comes from the task's range.
  const TaskEpisodeStart drawn = benchmark_episode_start(task, -1.0, seed);
  EXPECT_GE(drawn.plate_angle_rad, task.angle_min_rad);
  EXPECT_LE(drawn.plate_angle_rad, task.angle_max_rad);
}

TEST(LandingRules, TwinOptionsAndPeriodFollowTheTask) {
  TaskConfig task;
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
  EXPECT_EQ(physics_steps_per_action(task), 10);
}

TEST(LandingRules, PerchCommitCutsTheMotorsAtTheGoalOnly) {
  TaskConfig task;
  const physics::Airframe airframe = physics::load_airframe_by_name(task.airframe);
  LandingTask env(task, LandingTask::Mode::kBenchmark);
  const double angle = M_PI / 8.0;
  const Goal goal = env.goal_for_angle(angle);
  physics::SceneParams scene;
  scene.plate_angle_rad = angle;
  physics::Twin twin(airframe, scene, task_twin_options(task));

  // At the goal (pose aligned with the plate, at rest) at a policy tick: committed.
  physics::RigidBodyState at_goal;
  at_goal.p_WB_W = goal.segment<3>(GoalLayout::kPosition);
  at_goal.q_WB = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), goal.segment<3>(GoalLayout::kZAxis));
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
  TaskConfig no_commit = task;
  no_commit.commit_at_goal = false;
  PerchCommit off(no_commit, goal, airframe);
  off.after_step(twin);
  EXPECT_FALSE(off.committed());
  PerchCommit inactive;
  inactive.after_step(twin);
  EXPECT_FALSE(inactive.committed());
}

TEST(LandingRules, GoalIsTheLandingPointWithTheNormal) {
  const physics::Airframe airframe = physics::load_airframe_by_name(TaskConfig{}.airframe);
  const double angle = M_PI / 4.0;
  physics::SceneParams scene;
  scene.plate_angle_rad = angle;
  const physics::PlateFrame plate = physics::plate_frame(scene);
  const Goal g = landing_goal(airframe, angle);
  EXPECT_EQ(Eigen::Vector3d(g.segment<3>(GoalLayout::kPosition)), physics::landing_point_W(airframe, plate));
  EXPECT_NEAR((g.segment<3>(GoalLayout::kPosition) - plate.p_WP_W).dot(plate.normal_W()),
              physics::com_height_on_feet_m(airframe), 1e-12);
  EXPECT_NEAR(g.segment<3>(GoalLayout::kZAxis).dot(plate.normal_W()), 1.0, 1e-12);
  EXPECT_EQ(Eigen::Vector3d(g.segment<3>(GoalLayout::kVelocity)), Eigen::Vector3d::Zero());
}

TEST(LandingRules, ObservationOfTheFeatures) {
  TaskConfig task;
  physics::RigidBodyState s;
  s.p_WB_W = {0.1, -1.0, 2.0};
  s.v_WB_W = {0.0, 0.5, -0.2};
  s.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()));
  s.w_WB_B = {0.2, 0.0, 0.0};
  const Eigen::VectorXd f = landing_features(s, Eigen::Vector2d(0.25, -0.5), episode_clock_s(task, 150));
  EXPECT_DOUBLE_EQ(f[LandingFeatures::kTime], 3.0);
  const Goal g = landing_goal(physics::load_airframe_by_name(task.airframe), 0.0);
  Eigen::VectorXd obs(kLandingObsDim);
  landing_observation(f, g, task.episode_time_s, obs);
  EXPECT_EQ(Eigen::Vector3d(obs.segment<3>(0)), Eigen::Vector3d(s.p_WB_W - g.segment<3>(GoalLayout::kPosition)));
  EXPECT_NEAR((obs.segment<3>(6) - s.q_WB.toRotationMatrix().col(2)).norm(), 0.0, 1e-15);
  EXPECT_EQ(obs[15], 0.25);
  EXPECT_EQ(obs[16], -0.5);
  EXPECT_DOUBLE_EQ(obs[17], 3.0 / task.episode_time_s);
  // The state round-trips through the features.
  const physics::RigidBodyState back = state_from_features(f);
  EXPECT_EQ(back.p_WB_W, s.p_WB_W);
  EXPECT_NEAR(back.q_WB.angularDistance(s.q_WB), 0.0, 1e-15);
}

TEST(LandingRules, LearningTerminalOnContactSphereAndDistance) {
  TaskConfig task;
  physics::SceneParams scene;
  scene.plate_angle_rad = M_PI / 8.0;
  const physics::PlateFrame plate = physics::plate_frame(scene);
  const Eigen::Vector3d start(0.0, 0.0, 1.8);
  const Eigen::Vector3d centre = plate.p_WP_W - task.forbidden_radius_m * plate.normal_W();
  EXPECT_TRUE(in_forbidden_sphere(task, plate, centre));
  EXPECT_TRUE(in_forbidden_sphere(task, plate, plate.p_WP_W - 0.01 * plate.normal_W()));
  EXPECT_FALSE(in_forbidden_sphere(task, plate, plate.p_WP_W + 0.01 * plate.normal_W()));
  EXPECT_FALSE(learning_terminal(task, plate, start, start, false));
  EXPECT_TRUE(learning_terminal(task, plate, start, start, true));
  EXPECT_TRUE(learning_terminal(task, plate, centre, start, false));
  EXPECT_TRUE(learning_terminal(task, plate, start + Eigen::Vector3d(0, 0, task.out_of_bounds_m + 0.1), start, false));
}

// Where a learning episode ends, step by step: a terminal state at any physics step, the goal only
// at a policy tick and at the trainer's tolerance scale, never without one; latched.
TEST(LandingRules, LearningEndAtTerminalStatesAndAtTheScaledGoalOnTicks) {
  TaskConfig task;  // N = 10 physics steps per tick
  ASSERT_EQ(physics_steps_per_action(task), 10);
  const physics::PlateFrame plate = physics::plate_frame(physics::SceneParams{});
  const Goal goal = landing_goal(physics::load_airframe_by_name(task.airframe), 0.0);
  const Eigen::Vector3d start(0.0, 0.0, 1.8);
  physics::RigidBodyState at_goal;
  at_goal.p_WB_W = goal.segment<3>(GoalLayout::kPosition);
  physics::RigidBodyState near_goal = at_goal;  // inside the contract's box, outside half of it
  near_goal.p_WB_W.y() += 0.75 * task.tolerance.position_m;
  physics::RigidBodyState flying;
  flying.p_WB_W = start;

  EXPECT_EQ(LearningEnd().after_step(10, at_goal, true), "") << "inactive";

  LearningEnd scaled(task, goal, plate, start, 1.0);
  EXPECT_EQ(scaled.after_step(5, at_goal, false), "") << "not a policy tick";
  EXPECT_EQ(scaled.after_step(10, flying, false), "");
  EXPECT_EQ(scaled.after_step(20, at_goal, false), "learning_goal");
  EXPECT_EQ(scaled.after_step(21, flying, false), "learning_goal") << "latched";

  LearningEnd half(task, goal, plate, start, 0.5);
  EXPECT_EQ(half.after_step(10, near_goal, false), "") << "outside the curriculum's box";
  LearningEnd full(task, goal, plate, start, 1.0);
  EXPECT_EQ(full.after_step(10, near_goal, false), "learning_goal");

  LearningEnd unscaled(task, goal, plate, start, std::nullopt);
  EXPECT_EQ(unscaled.after_step(10, at_goal, false), "") << "no scale: the goal does not end it";
  EXPECT_EQ(unscaled.after_step(13, flying, true), "learning_terminal") << "a contact, mid-tick";
  LearningEnd far(task, goal, plate, start, std::nullopt);
  physics::RigidBodyState away = flying;
  away.p_WB_W.z() += task.out_of_bounds_m + 0.1;
  EXPECT_EQ(far.after_step(7, away, false), "learning_terminal");
}

TEST(LandingRules, BenchmarkEpisodesRunTheirRunOn) {
  TaskConfig task;
  EXPECT_EQ(max_policy_steps(task, TaskMode::kLearning), 300);
  EXPECT_EQ(max_policy_steps(task, TaskMode::kBenchmark), 300 + 200);
}

}  // namespace
}  // namespace perch::training
