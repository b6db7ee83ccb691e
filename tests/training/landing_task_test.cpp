#include "training/landing_task.h"

#include <cmath>

#include <gtest/gtest.h>

#include "training/rollout.h"

namespace perch::training {
namespace {

TaskConfig quick_task() {
  TaskConfig t;
  t.episode_time_s = 8.0;
  return t;
}

// The goal is the CoM with the feet resting on the plate, z_B along its normal.
TEST(LandingTaskTest, GoalPutsTheFeetOnThePlate) {
  LandingTask task(quick_task(), LandingTask::Mode::kLearning);
  const physics::Airframe airframe = physics::load_airframe_by_name("x500");
  for (double angle : benchmark_angles()) {
    const Goal g = task.goal_for_angle(angle);
    physics::SceneParams scene;
    scene.plate_angle_rad = angle;
    const physics::PlateFrame plate = physics::plate_frame(scene);
    EXPECT_NEAR((g.segment<3>(GoalLayout::kZAxis) - plate.normal_W()).norm(), 0.0, 1e-12);
    EXPECT_NEAR(g.segment<3>(GoalLayout::kZAxis).y(), std::sin(angle), 1e-12);  // leans toward +y (scene.h)
    EXPECT_EQ(g.segment<3>(GoalLayout::kVelocity), Eigen::Vector3d::Zero());
    EXPECT_EQ(g.segment<3>(GoalLayout::kAngularVelocity), Eigen::Vector3d::Zero());
    double lowest_gap = 1e9;
    for (const physics::FootSpec& foot : airframe.feet) {
      const Eigen::Vector3d p_foot = g.segment<3>(0) + plate.R_WP * foot.p_BF_B;
      lowest_gap = std::min(lowest_gap, plate.normal_W().dot(p_foot - plate.p_WP_W) - foot.radius_m);
    }
    EXPECT_NEAR(lowest_gap, 0.0, 1e-12) << "angle " << angle;
  }
}

TEST(LandingTaskTest, ObservationIsGoalRelative) {
  LandingTask task(quick_task(), LandingTask::Mode::kLearning);
  std::mt19937_64 rng(1);
  const EpisodeStart s = task.sample_start(rng, M_PI / 8);
  Eigen::VectorXd obs(kLandingObsDim), obs2(kLandingObsDim);
  task.spec().observe(s.features, s.goal, obs);
  Eigen::VectorXd shifted = s.goal;
  shifted.head<3>() += Eigen::Vector3d(0.5, -0.25, 1.0);
  task.spec().observe(s.features, shifted, obs2);
  EXPECT_NEAR((obs.head<3>() - obs2.head<3>() - Eigen::Vector3d(0.5, -0.25, 1.0)).norm(), 0.0, 1e-12);
  EXPECT_EQ(obs.tail<14>(), obs2.tail<14>());
  EXPECT_NEAR(obs.segment<3>(6).z(), 1.0, 1e-12);  // starts level
}

// The demonstrator flies to just above the goal position; on a flat plate that is the goal.
TEST(LandingTaskTest, DemonstratorReachesTheFlatGoalAndHoversNearTiltedOnes) {
  LandingTask task(quick_task(), LandingTask::Mode::kLearning);
  const ActionSource demo = [](GoalEnv& env, const Eigen::VectorXd&, const Eigen::VectorXd&) {
    return env.demonstrator_action();
  };
  std::mt19937_64 rng(2);
  const RolloutResult flat = run_episode(task, task.sample_start(rng, 0.0), demo);
  EXPECT_TRUE(flat.goal_reached);
  const RolloutResult steep = run_episode(task, task.sample_start(rng, M_PI / 4), demo);
  EXPECT_FALSE(steep.goal_reached);
  EXPECT_EQ(steep.episode.end, EpisodeEnd::kTruncated);  // no contact, no forbidden sphere: time limit
  EXPECT_EQ(steep.episode.length(), task.max_steps());
  const Eigen::Vector3d p_end = steep.episode.achieved_goal.col(steep.episode.length()).head<3>();
  EXPECT_LT((p_end - task.goal_for_angle(M_PI / 4).head<3>()).norm(), 0.3);
}

TEST(LandingTaskTest, ForbiddenSphereAndContactTerminateLearningRollouts) {
  LandingTask task(quick_task(), LandingTask::Mode::kLearning);
  std::mt19937_64 rng(3);
  EpisodeStart s = task.sample_start(rng, 0.0);
  // Just above the housing, inside the forbidden sphere under the landing point.
  s.features.head<3>() = task.goal_for_angle(0.0).head<3>() - Eigen::Vector3d(0, 0, 0.5);
  task.reset(s);
  EXPECT_EQ(task.step(Eigen::Vector2d::Zero()), StepStatus::kTerminal);
  // Falling onto the plate (motors asked to descend hard): contact ends it.
  s = task.sample_start(rng, 0.0);
  s.features.head<3>() = task.goal_for_angle(0.0).head<3>() + Eigen::Vector3d(0, 0, 0.03);
  task.reset(s);
  StepStatus st = StepStatus::kRunning;
  for (int i = 0; i < 50 && st == StepStatus::kRunning; ++i) st = task.step(Eigen::Vector2d(0.0, 1.0));
  EXPECT_EQ(st, StepStatus::kTerminal);
}

}  // namespace
}  // namespace perch::training
