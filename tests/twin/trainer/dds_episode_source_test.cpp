// A learning episode flown by a twin set over DDS becomes the trainer's replay rows exactly as
// the in-process learning rollout records the same flight (issue 18): twin (--learning-episodes)
// + control + policy, three processes under lockstep, collected here and converted by
// DdsEpisodeSource, against training::run_episode on LandingTask in learning mode from the same
// start with the same deterministic actor: every feature, achieved goal and action bit for bit,
// the same length, end and goal verdict. An episode that reaches the goal (π/8) and one that ends
// on a contact (1.0 rad, past what the model lands). The twin ends a learning episode one physics
// step after the state where those rows end (training::LearningEnd): at a terminal state always,
// at the goal when a trainer's demand gave the tolerance scale — without it, it flies on to the
// learning time limit. The hand-made cases of the source are in dds_train_test.cpp.
#include <chrono>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "perch_msgs/TrainerDemandPubSubTypes.h"
#include "policy/weight_file.h"
#include "tests/twin/participants/participant_test_support.h"
#include "training/landing_benchmark.h"
#include "training/landing_task.h"
#include "training/rollout.h"
#include "training/training_config.h"
#include "twin/dds/dds_endpoint.h"
#include "twin/dds/dds_names.h"
#include "twin/dds/episode_stream.h"
#include "twin/dds/trainer_demand_message.h"
#include "twin/trainer/dds_episode_source.h"

namespace perch::twin {
namespace {

using namespace std::chrono_literals;

const std::string kWeights = std::string(PERCH_SOURCE_DIR) + "/policy/models/landing_mlp_seed1.pnw";

// The learning episode of seed `seed` at `angle`, in-process and over DDS, row by row. With
// `demand`, a trainer's demand (data wanted, tolerance scale 1) is published and the twin waits
// for it (--await-demand). `outcome`: the twin's FINISHED outcome; at a learning end the twin
// streams exactly the states the rows use, no more (the rows' last state is the last streamed; the
// twin's one extra physics step after it is not streamed). Returns the number
// of steps the twin streamed (0 after a failure).
std::size_t expect_learning_episode_rows_equal(double angle, std::uint64_t seed, const std::string& ns,
                                               bool expect_goal, bool demand, const std::string& outcome) {
  const training::TaskConfig task = training::task_config_for_weights(kWeights);
  EXPECT_FALSE(task.residual);

  // In-process: the learning task from the start the twin draws for this seed (benchmark_episode_start's
  // draw), flown by the deterministic actor.
  training::ActorSnapshot actor;
  actor.params = policy::read_weights(kWeights, actor.spec);
  training::LandingTask env(task, training::LandingTask::Mode::kLearning);
  std::mt19937_64 start_rng(seed);
  const training::EpisodeStart start = env.sample_start(start_rng, angle);
  std::mt19937_64 rng(1);
  training::ActorRunner runner(actor, training::ExplorationNoise{}, rng);
  const training::ActionSource source = [&](training::GoalEnv&, const Eigen::VectorXd& goal,
                                            const Eigen::VectorXd& obs) { return runner.act(goal, obs, rng); };
  const training::RolloutResult local = training::run_episode(env, start, source);
  EXPECT_EQ(local.goal_reached, expect_goal) << "the in-process episode is not the case this test is for";
  if (local.goal_reached != expect_goal) return 0;

  // Over DDS: the twin flies the learning episode of the same seed.
  DdsParticipant trainer({test::test_domain_id(), "test_trainer"});
  EpisodeCollector collector(trainer, {ns});
  DdsWriter<perch_msgs::msg::dds_::TrainerDemand_PubSubType> demands(trainer, shared_topic(kTrainerDemandTopic),
                                                                     "latched_writer");
  if (demand) {
    training::ExplorationNoise none;
    EXPECT_TRUE(demands.write(to_message(0, 0, /*more_data=*/true, none, 0.0, /*tolerance_scale=*/1.0)));
  }
  std::vector<std::string> twin_args{"twin", "--ns", ns, "--task-of-weights", kWeights, "--learning-episodes"};
  twin_args.insert(twin_args.end(),
                   {"--plate-angle", test::exact(angle), "--seed", std::to_string(seed), "--episodes", "1"});
  twin_args.insert(twin_args.end(), {"--expect-readers", "2", "--expect-trainers", "1"});
  if (demand) twin_args.push_back("--await-demand");
  auto policy = test::start_perch({"policy", "--ns", ns, "--weights", kWeights});
  auto control = test::start_perch({"control", "--ns", ns, "--task-of-weights", kWeights, "--setpoint", "policy"});
  auto twin = test::start_perch(twin_args);
  const std::vector<CollectedEpisode> episodes = test::collect_first_episodes(collector, *twin, 50s);
  const auto rc = twin->wait_for(10s);
  const std::string log = twin->drain_output() + control->drain_output() + policy->drain_output();
  EXPECT_EQ(episodes.size(), 1u) << log;
  EXPECT_TRUE(rc.has_value() && *rc == 0) << log;
  if (episodes.size() != 1) return 0;
  EXPECT_FALSE(episodes[0].started.perch_commit()) << "a learning episode arms no perch commit";
  // No commit: the twin flies to one physics step past the learning time limit, or its judge's end.
  const int period = training::physics_steps_per_action(task);
  EXPECT_LE(episodes[0].steps.size(),
            static_cast<std::size_t>(training::max_policy_steps(task, training::TaskMode::kLearning) * period + 1));

  const DdsEpisodeSource dds_source(task);
  SourcedEpisode dds;
  EXPECT_EQ(dds_source.convert(episodes[0], dds), "");
  EXPECT_EQ(episodes[0].finished.outcome().to_string(), outcome);
  if (outcome.rfind("learning_", 0) == 0) EXPECT_EQ(episodes[0].steps.size(), dds.steps_used);
  const training::Episode& a = local.episode;
  const training::Episode& b = dds.episode;
  EXPECT_EQ(dds.goal_reached, local.goal_reached);
  EXPECT_EQ(b.end, a.end);
  EXPECT_EQ(b.last_state_counts, a.last_state_counts);
  EXPECT_EQ(b.length(), a.length()) << "in-process " << a.length() << " transitions, over DDS " << b.length();
  EXPECT_EQ(b.features.rows(), a.features.rows());
  if (b.length() != a.length() || b.features.rows() != a.features.rows()) return 0;
  [&] {
    for (int t = 0; t <= a.length(); ++t) {
      for (int i = 0; i < a.features.rows(); ++i)
        ASSERT_EQ(b.features(i, t), a.features(i, t)) << "feature " << i << ", tick " << t;
      for (int i = 0; i < a.achieved_goal.rows(); ++i)
        ASSERT_EQ(b.achieved_goal(i, t), a.achieved_goal(i, t)) << "achieved " << i << ", tick " << t;
      if (t < a.length()) {
        ASSERT_EQ(b.action(0, t), a.action(0, t)) << "tick " << t;
        ASSERT_EQ(b.action(1, t), a.action(1, t)) << "tick " << t;
      }
    }
  }();
  EXPECT_EQ(b.goal, a.goal);
  EXPECT_EQ(b.privileged, a.privileged);
  EXPECT_EQ(b.context, a.context);
  EXPECT_EQ(b.observed_features.cols(), a.observed_features.cols());
  std::printf("learning episode at %.4f rad: %d transitions, %s%s, %zu steps streamed, %s\n", angle, a.length(),
              a.end == training::EpisodeEnd::kTerminal ? "terminal" : "truncated",
              local.goal_reached ? ", goal reached" : "", episodes[0].steps.size(),
              episodes[0].finished.outcome().c_str());
  return episodes[0].steps.size();
}

TEST(DdsEpisodeSource, ALearningEpisodeThatReachesTheGoalGivesTheInProcessRows) {
  const training::TaskConfig task = training::task_config_for_weights(kWeights);
  const std::size_t limit = static_cast<std::size_t>(training::max_policy_steps(task, training::TaskMode::kLearning) *
                                                     training::physics_steps_per_action(task)) +
                            1;
  // Without a trainer's scale the goal does not end it: the twin flies to the learning limit.
  EXPECT_EQ(expect_learning_episode_rows_equal(M_PI / 8.0, 20261225, "lrn", /*expect_goal=*/true, false, "timeout"),
            limit);
  // With it, the episode ends one step after the goal's tick (the rows' last state streamed).
  const std::size_t with_demand = expect_learning_episode_rows_equal(M_PI / 8.0, 20261225, "lrd", /*expect_goal=*/true,
                                                                     /*demand=*/true, "learning_goal");
  EXPECT_GT(with_demand, 0u);
  EXPECT_LT(with_demand, limit);
  EXPECT_EQ((with_demand - 1) % static_cast<std::size_t>(training::physics_steps_per_action(task)), 0u)
      << "the goal is judged at a policy tick";
}

TEST(DdsEpisodeSource, ALearningEpisodeThatEndsOnAContactGivesTheInProcessRows) {
  const std::size_t steps = expect_learning_episode_rows_equal(1.0, 20261226, "lrc", /*expect_goal=*/false,
                                                               /*demand=*/false, "learning_terminal");
  EXPECT_GT(steps, 0u);
}

}  // namespace
}  // namespace perch::twin
