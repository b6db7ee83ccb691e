#include "training/landing_task.h"

#include <cmath>
#include <utility>

#include <gtest/gtest.h>

#include "physics/airframe.h"
#include "physics/twin.h"
#include "training/landing_rules.h"
#include "training/rollout.h"

namespace perch::training {
namespace {

TaskConfig quick_task() {
  TaskConfig t;
  t.episode_time_s = 8.0;
  return t;
}

// A start level at the goal pose of `angle`, `above_m` off the plate along its normal, sinking at
// vz (at angle 0 level at rest is a state the zero action holds).
EpisodeStart start_at_goal(LandingTask& task, std::mt19937_64& rng, double angle, double above_m, double vz) {
  const Goal g = task.goal_for_angle(angle);
  EpisodeStart s = task.sample_start(rng, angle);
  s.features.head<3>() = g.head<3>() + above_m * g.segment<3>(GoalLayout::kZAxis);
  s.features[LandingFeatures::kVelocity + 2] = vz;
  return s;
}

// The zero action: hold the position the policy sees.
const ActionSource kZeroAction = [](GoalEnv&, const Eigen::VectorXd&, const Eigen::VectorXd&) {
  return Eigen::VectorXd(Eigen::Vector2d::Zero());
};

// The goal is the CoM with the feet resting on the plate, z_B along its normal.
TEST(LandingTaskTest, GoalPutsTheFeetOnThePlate) {
  LandingTask task(quick_task(), LandingTask::Mode::kLearning);
  const physics::Airframe airframe = physics::load_airframe_by_name(quick_task().airframe);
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
  EXPECT_EQ(obs.tail<15>(), obs2.tail<15>());
  EXPECT_EQ(obs[17], 0.0);                         // the episode's clock starts at 0
  EXPECT_NEAR(obs.segment<3>(6).z(), 1.0, 1e-12);  // starts level
}

// The hover demonstrator flies to just above the goal position; on a flat plate that is the goal.
TEST(LandingTaskTest, HoverDemonstratorReachesTheFlatGoalAndHoversNearTiltedOnes) {
  TaskConfig config = quick_task();
  config.demonstrator = "hover";
  LandingTask task(config, LandingTask::Mode::kLearning);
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

// The perching demonstrator (the default) reaches the whole goal — position, rest, tilt, rate —
// on the benchmark's target inclines, without touching the camera first.
TEST(LandingTaskTest, PerchingDemonstratorReachesTiltedGoals) {
  LandingTask task(quick_task(), LandingTask::Mode::kLearning);
  const ActionSource demo = [](GoalEnv& env, const Eigen::VectorXd&, const Eigen::VectorXd&) {
    return env.demonstrator_action();
  };
  std::mt19937_64 rng(5);
  for (double angle : {0.0, M_PI / 8, M_PI / 4}) {
    for (int i = 0; i < 3; ++i) {
      const RolloutResult r = run_episode(task, task.sample_start(rng, angle), demo);
      EXPECT_TRUE(r.goal_reached) << "angle " << angle << " episode " << i;
      EXPECT_FALSE(task.camera_touched()) << "angle " << angle << " episode " << i;
    }
  }
}

// Benchmark mode with the perch commit: once the goal is reached in flight the motors are cut,
// the drone drops onto the plate and the judge decides (landed for the demonstrator at π/4,
// which the stock x500 skids could not hold); without the commit nothing is cut.
TEST(LandingTaskTest, BenchmarkCommitCutsTheMotorsAtTheGoal) {
  for (bool commit : {true, false}) {
    TaskConfig config = quick_task();
    config.commit_at_goal = commit;
    LandingTask task(config, LandingTask::Mode::kBenchmark);
    std::mt19937_64 rng(6);
    task.reset(task.sample_start(rng, M_PI / 4));
    bool reached = false;
    for (int t = 0; t < task.max_steps(); ++t) {
      const bool was_committed = task.committed();
      const StepStatus st = task.step(task.demonstrator_action());
      reached = reached || task.committed();
      // One policy step (20 ms, motor lag 12.5 ms) after the commit the rotors have spun down
      // from the ~900 rad/s of the braking thrust, whatever the demonstrator asks.
      if (was_committed)
        EXPECT_LT(task.twin().rotor_speeds().maxCoeff(), 0.3 * task.twin().airframe().rotor_speed_max_radps);
      if (st == StepStatus::kTerminal) break;
    }
    EXPECT_EQ(reached, commit);
    if (commit) EXPECT_EQ(task.twin().judge().outcome, physics::Outcome::kLanded);
  }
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

// The benchmark judges the goal in flight only: in learning, the state a step into contact
// reaches never counts as a goal (TaskConfig::reward_before_contact).
TEST(LandingTaskTest, AStateInContactNeverCountsAsAGoal) {
  for (bool rule : {true, false}) {
    TaskConfig t = quick_task();
    t.reward_before_contact = rule;
    LandingTask task(t, LandingTask::Mode::kLearning);
    std::mt19937_64 rng(3);
    EpisodeStart s = task.sample_start(rng, 0.0);
    // Just above the goal, falling at 1 m/s (too fast for the goal in flight) onto the plate.
    s.features.head<3>() = task.goal_for_angle(0.0).head<3>() + Eigen::Vector3d(0, 0, 0.03);
    s.features[LandingFeatures::kVelocity + 2] = -1.0;
    task.reset(s);
    EXPECT_TRUE(task.goal_counts());
    StepStatus st = StepStatus::kRunning;
    for (int i = 0; i < 50 && st == StepStatus::kRunning; ++i) {
      st = task.step(Eigen::Vector2d(0.0, 1.0));
      if (st == StepStatus::kRunning) EXPECT_TRUE(task.goal_counts()) << "step " << i;
    }
    ASSERT_EQ(st, StepStatus::kTerminal);
    EXPECT_EQ(task.goal_counts(), !rule);
    // A rollout into the plate: the episode's last state is marked, so HER never uses it.
    const ActionSource down = [](GoalEnv&, const Eigen::VectorXd&, const Eigen::VectorXd&) {
      return Eigen::VectorXd(Eigen::Vector2d(0.0, 1.0));
    };
    const RolloutResult r = run_episode(task, s, down);
    if (rule) {
      EXPECT_EQ(r.episode.end, EpisodeEnd::kTerminal);
      EXPECT_FALSE(r.episode.last_state_counts);
      EXPECT_FALSE(r.goal_reached);
    } else {
      // The old rule: the state after touching down, slowed by the contact, "reaches" the goal.
      EXPECT_TRUE(r.goal_reached);
    }
  }
}

// verify_landing: a goal counts only if the perch commit from it lands; the episode reports the
// goal state, not the state after the drop.
TEST(LandingTaskTest, VerifiedGoalsCountOnlyWhenTheCommitLands) {
  TaskConfig t = quick_task();
  t.verify_landing = true;
  LandingTask task(t, LandingTask::Mode::kLearning);
  const double angle = 0.0;  // level at rest is then a state the zero action holds
  std::mt19937_64 rng(5);
  const Goal g = task.goal_for_angle(angle);
  // The drone starts level at the goal pose, `above_m` off the plate, sinking at vz.
  auto at_goal = [&](double above_m, double vz) { return start_at_goal(task, rng, angle, above_m, vz); };
  const ActionSource& zero = kZeroAction;
  // Near the plate and slow: the drop lands, the goal counts.
  RolloutResult soft = run_episode(task, at_goal(0.01, 0.0), zero);
  EXPECT_TRUE(soft.goal_reached);
  EXPECT_TRUE(soft.episode.last_state_counts);
  EXPECT_EQ(soft.episode.length(), 1);
  EXPECT_GT(sparse_reward(soft.episode.achieved_goal.col(1), g, t.tolerance),
            0.5);  // the goal state, not the rest pose after the drop
  // 9 cm up, sinking at 0.28 m/s: inside every tolerance, but a drop from there hits at > 1 m/s.
  RolloutResult hard = run_episode(task, at_goal(0.09, -0.28), zero);
  EXPECT_FALSE(hard.goal_reached);
  EXPECT_FALSE(hard.episode.last_state_counts);
  EXPECT_EQ(hard.episode.end, EpisodeEnd::kTerminal);
  EXPECT_NE(task.twin().judge().outcome, physics::Outcome::kLanded);
  // The episode's last state is the goal state (within every tolerance): its commit was vetoed.
  EXPECT_GT(sparse_reward(hard.episode.achieved_goal.col(hard.episode.length()), g, t.tolerance), 0.5)
      << goal_part_ratios(hard.episode.achieved_goal.col(hard.episode.length()), g, t.tolerance).transpose();
}

// The tolerance curriculum: the learning reward's position and velocity tolerances shrink with
// the trainer's progress to tolerance_scale_final × the contract's; copies of the spec follow.
TEST(LandingTaskTest, ToleranceCurriculumTightensTheLearningReward) {
  TaskConfig t = quick_task();
  t.tolerance_scale_final = 0.5;
  LandingTask task(t, LandingTask::Mode::kLearning);
  const GoalTaskSpec copy = task.spec();
  const Goal g = task.goal_for_angle(0.3);
  Goal off = g;
  off[GoalLayout::kPosition + 1] += 0.07;  // inside the contract's 0.1 m, outside 0.05 m
  EXPECT_EQ(copy.reward(off, g), 1.0);
  task.set_progress(0.5);
  EXPECT_DOUBLE_EQ(task.learning_tolerance().position_m, 0.075);
  EXPECT_DOUBLE_EQ(task.learning_tolerance().velocity_mps, 0.225);
  EXPECT_DOUBLE_EQ(task.learning_tolerance().z_axis, t.tolerance.z_axis);
  EXPECT_EQ(copy.reward(off, g), 1.0);
  task.set_progress(1.0);
  EXPECT_EQ(copy.reward(off, g), 0.0);
  EXPECT_EQ(copy.reward(g, g), 1.0);
  // The benchmark never hears of the curriculum: its reward is the contract's.
  LandingTask bench(t, LandingTask::Mode::kBenchmark);
  EXPECT_EQ(bench.spec().reward(off, g), 1.0);
}

// commit_drop_speed_mps: a state inside every tolerance counts as a learning goal only where the
// perch commit's drop from it would be soft; relabelled goals follow the same rule, the benchmark
// never does.
TEST(LandingTaskTest, CommitDropSpeedLimitsTheLearningGoal) {
  TaskConfig t = quick_task();
  t.commit_drop_speed_mps = 0.8;
  LandingTask task(t, LandingTask::Mode::kLearning);
  const GoalTaskSpec copy = task.spec();
  for (double angle : {0.0, M_PI / 4}) {
    const Goal g = task.goal_for_angle(angle);
    Goal high = g;  // 9 cm up along the normal, sinking at 0.28 m/s: inside the contract, a hard drop
    high.head<3>() += 0.09 * g.segment<3>(GoalLayout::kZAxis);
    high[GoalLayout::kVelocity + 2] = -0.28;
    ASSERT_GT(sparse_reward(high, g, t.tolerance), 0.5);
    EXPECT_GT(commit_drop_speed(high, g), 0.8);
    EXPECT_EQ(copy.reward(high, g), 0.0) << angle;
    Goal low = g;  // 1 cm up, sinking at 0.2 m/s
    low.head<3>() += 0.01 * g.segment<3>(GoalLayout::kZAxis);
    low[GoalLayout::kVelocity + 2] = -0.2;
    EXPECT_EQ(copy.reward(low, g), 1.0) << angle;
    // A hindsight goal: the same rule about whatever goal it is judged against.
    EXPECT_EQ(copy.reward(high, high), 1.0);
    EXPECT_EQ(copy.reward(g, g), 1.0);
    // The benchmark's reward is the contract's.
    LandingTask bench(t, LandingTask::Mode::kBenchmark);
    EXPECT_EQ(bench.spec().reward(high, g), 1.0);
    // Off (0), the rule is gone.
    TaskConfig off = t;
    off.commit_drop_speed_mps = 0.0;
    EXPECT_EQ(LandingTask(off, LandingTask::Mode::kLearning).spec().reward(high, g), 1.0);
  }
}

// With commit_drop_speed_mps, the contract's goal box ends a learning episode (the benchmark's
// commit fires there): a hard entry is a failed terminal, a soft one the goal. Not in the
// benchmark, nor with the rule off.
TEST(LandingTaskTest, AHardEntryIntoTheGoalBoxEndsALearningEpisode) {
  TaskConfig t = quick_task();
  t.commit_drop_speed_mps = 0.9;
  LandingTask task(t, LandingTask::Mode::kLearning);
  const double angle = 0.0;  // level at rest is then a state the zero action holds
  std::mt19937_64 rng(7);
  auto at_goal = [&](double above_m, double vz) { return start_at_goal(task, rng, angle, above_m, vz); };
  const ActionSource& zero = kZeroAction;
  ASSERT_TRUE(task.spec().ends);
  const RolloutResult hard = run_episode(task, at_goal(0.08, -0.2), zero);
  EXPECT_FALSE(hard.goal_reached);
  EXPECT_EQ(hard.episode.end, EpisodeEnd::kTerminal);
  EXPECT_EQ(hard.episode.length(), 1);
  const RolloutResult soft = run_episode(task, at_goal(0.005, 0.0), zero);
  EXPECT_TRUE(soft.goal_reached);
  EXPECT_EQ(soft.episode.length(), 1);
  EXPECT_FALSE(LandingTask(t, LandingTask::Mode::kBenchmark).spec().ends);
  TaskConfig off = t;
  off.commit_drop_speed_mps = 0.0;
  LandingTask plain(off, LandingTask::Mode::kLearning);
  EXPECT_FALSE(plain.spec().ends);
  EXPECT_TRUE(run_episode(plain, at_goal(0.08, -0.2), zero).goal_reached);  // the contract's box alone
}

// commit_drop_from: before that point of the budget the goal is the tolerances alone (reward and
// episode end); from it on, the drop rule judges every goal, copies of the spec included.
TEST(LandingTaskTest, CommitDropRuleAppliesFromItsPointOfTheBudget) {
  TaskConfig t = quick_task();
  t.commit_drop_speed_mps = 0.8;
  t.commit_drop_from = 0.5;
  LandingTask task(t, LandingTask::Mode::kLearning);
  const GoalTaskSpec copy = task.spec();
  const Goal g = task.goal_for_angle(M_PI / 8);
  Goal high = g;  // inside the contract, a hard drop (as in CommitDropSpeedLimitsTheLearningGoal)
  high.head<3>() += 0.09 * g.segment<3>(GoalLayout::kZAxis);
  high[GoalLayout::kVelocity + 2] = -0.28;
  ASSERT_TRUE(copy.ends);
  EXPECT_EQ(copy.reward(high, g), 1.0);
  EXPECT_FALSE(copy.ends(high, g));
  task.set_progress(0.49);
  EXPECT_EQ(copy.reward(high, g), 1.0);
  task.set_progress(0.5);
  EXPECT_EQ(copy.reward(high, g), 0.0);
  EXPECT_TRUE(copy.ends(high, g));
  task.set_progress(0.2);  // a resumed or replayed schedule follows the progress both ways
  EXPECT_EQ(copy.reward(high, g), 1.0);
  EXPECT_FALSE(copy.ends(high, g));
}

// commit_drop_speed bounds the perch commit's touchdown from above, closely: the twin starts at
// the goal attitude, `above_m` off the plate along its normal, sinking, the rotors at hover speed,
// and gets the commit's idle command from the first step; the judge's touchdown speed is a little
// below the free-fall prediction (the thrust, decaying through the motor lag, pushes away from the
// plate).
TEST(LandingTaskTest, CommitDropSpeedBoundsTheCommitsTouchdown) {
  const TaskConfig t = quick_task();
  const physics::Airframe airframe = physics::load_airframe_by_name(t.airframe);
  LandingTask task(t, LandingTask::Mode::kLearning);
  physics::Twin twin(airframe, physics::SceneParams{}, task_twin_options(t));
  const Eigen::VectorXd idle = idle_command(airframe);
  for (double angle : {0.0, M_PI / 8, M_PI / 4}) {
    for (const auto& [above_m, vn] : {std::pair{0.02, 0.1}, std::pair{0.05, 0.2}, std::pair{0.08, 0.25}}) {
      const Goal g = task.goal_for_angle(angle);
      const Eigen::Vector3d n = g.segment<3>(GoalLayout::kZAxis);
      physics::RigidBodyState s;
      s.p_WB_W = g.head<3>() + above_m * n;
      s.v_WB_W = -vn * n;
      s.q_WB = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), n);
      const double predicted = commit_drop_speed(achieved_goal(s), g);
      twin.set_plate_angle(angle);
      twin.reset(s);
      for (int k = 0; k < 1000 && twin.judge().touchdown_speed_mps < 0.0; ++k) (void)twin.step(idle);
      const double measured = twin.judge().touchdown_speed_mps;
      ASSERT_GT(measured, 0.0) << angle << " " << above_m;  // a first contact, soft or not
      // Measured here: 90-95 % of the prediction, 80 % once (π/8, 8 cm).
      EXPECT_LT(measured, predicted + 0.01) << angle << " " << above_m;
      EXPECT_GT(measured, 0.75 * predicted) << angle << " " << above_m;
    }
  }
}

// An episode reset to a mid-way state at t0 ends when its clock reaches episode_time, so the
// clock feature never leaves [0, 1] (TaskConfig::clock_in_range); without the rule it runs
// max_steps more steps.
TEST(LandingTaskTest, ResetEpisodesEndOnTheTasksClock) {
  for (bool rule : {true, false}) {
    TaskConfig t = quick_task();
    t.clock_in_range = rule;
    LandingTask task(t, LandingTask::Mode::kLearning);
    std::mt19937_64 rng(4);
    EpisodeStart s = task.sample_start(rng, 0.0);
    const double t0 = 6.0;  // of 8 s
    s.features[LandingFeatures::kTime] = t0;
    const ActionSource& hover = kZeroAction;
    const RolloutResult r = run_episode(task, s, hover);
    EXPECT_EQ(r.episode.end, EpisodeEnd::kTruncated);
    const int expected =
        rule ? static_cast<int>(std::lround((t.episode_time_s - t0) * t.policy_rate_hz)) : task.max_steps();
    EXPECT_EQ(r.episode.length(), expected);
    const double last_clock = r.episode.features(LandingFeatures::kTime, r.episode.length()) / t.episode_time_s;
    if (rule)
      EXPECT_NEAR(last_clock, 1.0, 1e-9);
    else
      EXPECT_GT(last_clock, 1.5);
  }
}

// μ's observation channel (physics::ObservationModel) between the twin and the policy.
EpisodeStart start_with_mu(LandingTask& task, const physics::DynamicsParams& mu) {
  std::mt19937_64 rng(11);
  EpisodeStart s = task.sample_start(rng, M_PI / 8);
  const std::vector<double> v = mu.to_vector();
  s.privileged = Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
  return s;
}

// Observed and true features of `steps` policy steps under a constant action (column 0: the start).
std::pair<Eigen::MatrixXd, Eigen::MatrixXd> fly(LandingTask& task, const EpisodeStart& s, int steps) {
  task.reset(s);
  Eigen::MatrixXd truth(LandingFeatures::kDim, steps + 1), seen(LandingFeatures::kDim, steps + 1);
  truth.col(0) = task.features();
  seen.col(0) = task.observed_features();
  for (int t = 1; t <= steps; ++t) {
    (void)task.step(Eigen::Vector2d(0.3, 0.4));
    truth.col(t) = task.features();
    seen.col(t) = task.observed_features();
  }
  return {truth, seen};
}

// A latency of one policy period (10 physics steps of 2 ms at 50 Hz) shows the policy exactly the
// state of the previous tick; its own last action and the clock are never late.
TEST(LandingTaskTest, ObservationLatencyDelaysTheStateByExactlyItsSteps) {
  const TaskConfig config = quick_task();
  LandingTask task(config, LandingTask::Mode::kLearning);
  physics::DynamicsParams mu;
  mu.latency_steps = physics_steps_per_action(config);
  ASSERT_EQ(mu.latency_steps, 10);
  const EpisodeStart s = start_with_mu(task, mu);
  const auto [truth, seen] = fly(task, s, 20);
  EXPECT_FALSE(task.observation_is_truth());
  constexpr int kState = LandingFeatures::kPrevAction;  // position, velocity, attitude, rate
  EXPECT_EQ(seen.col(0), truth.col(0));
  for (int t = 1; t <= 20; ++t) {
    EXPECT_EQ(seen.col(t).head<kState>(), truth.col(t - 1).head<kState>()) << "tick " << t;
    EXPECT_EQ(seen.col(t).tail<3>(), truth.col(t).tail<3>()) << "tick " << t;
  }
  EXPECT_GT((truth.col(20) - truth.col(19)).head<3>().norm(), 1e-3);  // it moved: the check has teeth
}

// White noise of μ's standard deviations, zero mean, on what the policy sees; the same start sees
// the same noise; the nominal μ sees the truth and a rollout then records no second copy.
TEST(LandingTaskTest, ObservationNoiseHasTheStandardDeviationsOfMu) {
  LandingTask task(quick_task(), LandingTask::Mode::kLearning);
  physics::DynamicsParams mu;
  mu.position_noise_std_m = 0.02;
  mu.velocity_noise_std_mps = 0.1;
  const EpisodeStart s = start_with_mu(task, mu);
  const auto [truth, seen] = fly(task, s, 300);
  const Eigen::MatrixXd err = (seen - truth).topRows<6>().rightCols(300);
  for (int i = 0; i < 6; ++i) {
    const double sigma = i < 3 ? 0.02 : 0.1;
    const double mean = err.row(i).mean();
    const double std = std::sqrt((err.row(i).array() - mean).square().mean());
    EXPECT_NEAR(std, sigma, 0.15 * sigma) << "component " << i;
    EXPECT_NEAR(mean, 0.0, 4.0 * sigma / std::sqrt(300.0)) << "component " << i;
  }
  EXPECT_EQ(fly(task, s, 300).second, seen);

  const ActionSource& hover = kZeroAction;
  const Episode noisy = run_episode(task, s, hover).episode;
  ASSERT_EQ(noisy.observed_features.cols(), noisy.features.cols());
  EXPECT_GT((noisy.observed_features - noisy.features).cwiseAbs().maxCoeff(), 1e-3);
  const Episode clean = run_episode(task, start_with_mu(task, physics::DynamicsParams{}), hover).episode;
  EXPECT_TRUE(task.observation_is_truth());
  EXPECT_EQ(clean.observed_features.size(), 0);
}

// Residual mode (TaskConfig::residual): with no correction the task flies the perching
// demonstrator exactly, its action ending every feature vector; a correction is scaled and clipped.
TEST(LandingTaskTest, ResidualModeCorrectsThePerchingDemonstrator) {
  TaskConfig plain = quick_task();
  TaskConfig residual = plain;
  residual.residual = true;
  residual.residual_scale = 0.5;
  LandingTask a(residual, LandingTask::Mode::kLearning), b(plain, LandingTask::Mode::kLearning);
  EXPECT_EQ(a.spec().obs_dim, kResidualObsDim);
  EXPECT_EQ(a.spec().feature_dim, kResidualFeatureDim);
  std::mt19937_64 rng_a(5), rng_b(5);
  const EpisodeStart sa = a.sample_start(rng_a, M_PI / 8), sb = b.sample_start(rng_b, M_PI / 8);
  a.reset(sa);
  b.reset(sb);
  for (int t = 0; t < 100; ++t) {
    const Eigen::VectorXd demo = b.demonstrator_action();
    const Eigen::VectorXd fa = a.features();
    ASSERT_EQ(fa.head<LandingFeatures::kDim>(), b.features()) << "tick " << t;
    ASSERT_EQ(fa.tail<2>(), demo) << "tick " << t;                 // a_demo ends the features
    EXPECT_EQ(a.demonstrator_action(), Eigen::VectorXd::Zero(2));  // no correction
    (void)a.step(Eigen::VectorXd::Zero(2));
    (void)b.step(demo);
  }
  Eigen::VectorXd obs(kResidualObsDim);
  a.spec().observe(a.features(), sa.goal, obs);
  EXPECT_EQ(obs.tail<2>(), a.features().tail<2>());

  EXPECT_EQ(residual_action(Eigen::Vector2d(0.2, -0.9), Eigen::Vector2d(0.4, -3.0), 0.5), Eigen::Vector2d(0.4, -1.0));
  TaskConfig hover = residual;
  hover.demonstrator = "hover";
  try {
    LandingTask bad(hover, LandingTask::Mode::kLearning);
    FAIL() << "a residual on the hover demonstrator was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("hover"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace perch::training
