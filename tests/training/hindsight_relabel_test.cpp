#include "training/hindsight_relabel.h"

#include <cmath>
#include <set>

#include <gtest/gtest.h>

#include "tests/training/line_task.h"

namespace perch::training {
namespace {

using testing::line_episode;
using testing::line_spec;

TEST(HindsightRelabelTest, StrategiesDrawFromTheirRanges) {
  std::mt19937_64 rng(1);
  const int length = 6;
  for (int t = 0; t < length; ++t) {
    std::set<int> future, episode, final_;
    for (int i = 0; i < 2000; ++i) {
      future.insert(hindsight_index(HerStrategy::kFuture, t, length, rng));
      episode.insert(hindsight_index(HerStrategy::kEpisode, t, length, rng));
      final_.insert(hindsight_index(HerStrategy::kFinal, t, length, rng));
    }
    // future: exactly {t+1, …, L}; episode: {1, …, L}; final: {L}.
    EXPECT_EQ(*future.begin(), t + 1);
    EXPECT_EQ(*future.rbegin(), length);
    EXPECT_EQ(static_cast<int>(future.size()), length - t);
    EXPECT_EQ(static_cast<int>(episode.size()), length);
    EXPECT_EQ(*episode.begin(), 1);
    EXPECT_EQ(final_, std::set<int>{length});
  }
}

TEST(HindsightRelabelTest, RelabelProbabilityIsKOverKPlusOneForEachK) {
  const GoalTaskSpec spec = line_spec(true);
  Episode ep = line_episode(10, EpisodeEnd::kTruncated);
  for (HerStrategy s : {HerStrategy::kFuture, HerStrategy::kEpisode, HerStrategy::kFinal}) {
    for (int k : {0, 1, 4, 8}) {
      HerParams params{s, k};
      std::mt19937_64 rng(3);
      int relabelled = 0;
      const int n = 20000;
      for (int i = 0; i < n; ++i) {
        const RelabelledTransition tr = relabel(spec, params, {&ep, 3}, rng);
        relabelled += tr.relabelled;
        if (!tr.relabelled) {
          EXPECT_EQ(tr.goal[0], 1000.0);
        }
      }
      EXPECT_NEAR(relabelled / double(n), k / (1.0 + k), 0.015)  // ≈ 4σ at n = 20000
          << to_string(s) << " k=" << k;
    }
  }
  EXPECT_EQ(HerParams({HerStrategy::kNone, 4}).relabel_probability(), 0.0);
}

// Relabelled rewards are recomputed from the next state's achieved goal under the new goal.
TEST(HindsightRelabelTest, RelabelledRewardsAreRecomputed) {
  const GoalTaskSpec spec = line_spec(true);
  Episode ep = line_episode(8, EpisodeEnd::kTruncated);
  std::mt19937_64 rng(5);
  for (HerStrategy s : {HerStrategy::kFuture, HerStrategy::kEpisode, HerStrategy::kFinal}) {
    int hits = 0;
    for (int i = 0; i < 5000; ++i) {
      const int t = i % 8;
      const RelabelledTransition tr = relabel(spec, {s, 4}, {&ep, t}, rng);
      const double expected = std::abs(tr.goal[0] - (t + 1)) < 0.5 ? 1.0 : 0.0;
      EXPECT_EQ(tr.reward, expected);
      // A reached goal is terminal here; otherwise this truncated episode always bootstraps.
      EXPECT_EQ(tr.bootstrap, expected > 0.5 ? 0.0 : 1.0);
      hits += tr.reward > 0.5;
    }
    EXPECT_GT(hits, 0) << to_string(s);
  }
  // final on the last transition: the goal is its own next state, reward 1.
  const RelabelledTransition last = relabel(spec, {HerStrategy::kFinal, 1000}, {&ep, 7}, rng);
  ASSERT_TRUE(last.relabelled);
  EXPECT_EQ(last.goal[0], 8.0);
  EXPECT_EQ(last.reward, 1.0);
}

TEST(HindsightRelabelTest, TruncationBootstrapsTerminalDoesNot) {
  const GoalTaskSpec spec = line_spec(false);
  Episode truncated = line_episode(5, EpisodeEnd::kTruncated);
  Episode terminal = line_episode(5, EpisodeEnd::kTerminal);
  const Eigen::VectorXd far = Eigen::VectorXd::Constant(1, 1000.0);
  // Last transition: the time limit is not a property of the state, a crash is.
  EXPECT_EQ(label_transition(spec, {&truncated, 4}, far, false).bootstrap, 1.0);
  EXPECT_EQ(label_transition(spec, {&terminal, 4}, far, false).bootstrap, 0.0);
  // Earlier transitions of the terminal episode bootstrap.
  EXPECT_EQ(label_transition(spec, {&terminal, 3}, far, false).bootstrap, 1.0);
  // Without goal_is_terminal, reaching the goal still bootstraps.
  EXPECT_EQ(label_transition(spec, {&truncated, 1}, Eigen::VectorXd::Constant(1, 2.0), true).bootstrap, 1.0);
}

// GoalTaskSpec::ends: a state the spec ends without a reward is a failed terminal under that goal,
// own or relabelled; where the reward is 1 it is the goal.
TEST(HindsightRelabelTest, AStateThatEndsTheGoalWithoutItsRewardIsAFailedTerminal) {
  GoalTaskSpec spec = line_spec(true);
  // Within 2 of the goal ends it; only within 0.5 is it reached (the reward).
  spec.ends = [](const Eigen::Ref<const Eigen::VectorXd>& a, const Eigen::Ref<const Eigen::VectorXd>& d) {
    return std::abs(a[0] - d[0]) < 2.0;
  };
  Episode ep = line_episode(10, EpisodeEnd::kTruncated);
  const ReturnParams three{3, 0.9};
  // Goal 6 from t = 2: s_3 is 3 away, s_4 2 (not < 2), s_5 1: ended on the third step, without
  // a reward.
  RelabelledTransition tr = label_transition(spec, {&ep, 2}, Eigen::VectorXd::Constant(1, 6.0), true, three);
  EXPECT_EQ(tr.steps, 3);
  EXPECT_DOUBLE_EQ(tr.reward, 0.0);
  EXPECT_DOUBLE_EQ(tr.bootstrap, 0.0);
  // Goal 4.2: s_3 is 1.2 away (ends, no reward) on the first step.
  tr = label_transition(spec, {&ep, 2}, Eigen::VectorXd::Constant(1, 4.2), true, three);
  EXPECT_EQ(tr.steps, 1);
  EXPECT_DOUBLE_EQ(tr.reward, 0.0);
  EXPECT_DOUBLE_EQ(tr.bootstrap, 0.0);
  // Goal 3: s_3 reaches it, reward 1.
  tr = label_transition(spec, {&ep, 2}, Eigen::VectorXd::Constant(1, 3.0), true, three);
  EXPECT_EQ(tr.steps, 1);
  EXPECT_DOUBLE_EQ(tr.reward, 1.0);
  EXPECT_DOUBLE_EQ(tr.bootstrap, 0.0);
  // Far from every goal, nothing ends: bootstrap γ² after three steps.
  tr = label_transition(spec, {&ep, 2}, Eigen::VectorXd::Constant(1, 1000.0), false, three);
  EXPECT_EQ(tr.steps, 3);
  EXPECT_DOUBLE_EQ(tr.bootstrap, 0.9 * 0.9);
}

// n-step returns on a known chain (states 0..L, goal k reached at s_k; γ = 0.9).
TEST(HindsightRelabelTest, NStepReturnsOnAKnownChain) {
  const GoalTaskSpec spec = line_spec(true);
  Episode ep = line_episode(10, EpisodeEnd::kTruncated);
  const ReturnParams three{3, 0.9};
  const Eigen::VectorXd far = Eigen::VectorXd::Constant(1, 1000.0);
  // No reward in reach: y = 0 + γ³ Q'(s_{t+3}), stored as bootstrap γ² (the target adds γ ·).
  RelabelledTransition tr = label_transition(spec, {&ep, 2}, far, false, three);
  EXPECT_EQ(tr.steps, 3);
  EXPECT_DOUBLE_EQ(tr.reward, 0.0);
  EXPECT_DOUBLE_EQ(tr.bootstrap, 0.9 * 0.9);
  // Goal s_5 reached on the third step from t = 2: reward γ², terminal.
  tr = label_transition(spec, {&ep, 2}, Eigen::VectorXd::Constant(1, 5.0), true, three);
  EXPECT_EQ(tr.steps, 3);
  EXPECT_DOUBLE_EQ(tr.reward, 0.9 * 0.9);
  EXPECT_DOUBLE_EQ(tr.bootstrap, 0.0);
  // Reached on the second step: the return stops there (goal_is_terminal).
  tr = label_transition(spec, {&ep, 2}, Eigen::VectorXd::Constant(1, 4.0), true, three);
  EXPECT_EQ(tr.steps, 2);
  EXPECT_DOUBLE_EQ(tr.reward, 0.9);
  EXPECT_DOUBLE_EQ(tr.bootstrap, 0.0);
  // Near the end of a truncated episode: bootstrap from s_L after 2 steps (γ¹).
  tr = label_transition(spec, {&ep, 8}, far, false, three);
  EXPECT_EQ(tr.steps, 2);
  EXPECT_DOUBLE_EQ(tr.bootstrap, 0.9);
  // ... and of a terminal one: no bootstrap.
  Episode crashed = line_episode(10, EpisodeEnd::kTerminal);
  tr = label_transition(spec, {&crashed, 8}, far, false, three);
  EXPECT_EQ(tr.steps, 2);
  EXPECT_DOUBLE_EQ(tr.bootstrap, 0.0);
  // n = 1 is the one-step target exactly.
  tr = label_transition(spec, {&ep, 2}, far, false, ReturnParams{1, 0.9});
  EXPECT_EQ(tr.steps, 1);
  EXPECT_DOUBLE_EQ(tr.bootstrap, 1.0);
}

// A task with its own reward (Episode::reward, the reference suite's dense rewards): under the
// episode's own goal the stored rewards make the n-step return; a hindsight goal's reward is
// still the spec's.
TEST(HindsightRelabelTest, StoredRewardsAreTheReturnUnderTheEpisodesGoal) {
  const GoalTaskSpec spec = line_spec(false);
  Episode ep = line_episode(6, EpisodeEnd::kTerminal);
  ep.reward = Eigen::RowVectorXd::LinSpaced(6, -1.0, -6.0);  // r_t = −(t + 1)
  RelabelledTransition tr = label_transition(spec, {&ep, 1}, ep.goal, false, ReturnParams{3, 0.5});
  EXPECT_EQ(tr.steps, 3);
  EXPECT_DOUBLE_EQ(tr.reward, -2.0 + 0.5 * -3.0 + 0.25 * -4.0);
  EXPECT_DOUBLE_EQ(tr.bootstrap, 0.25);
  // The last transition of a terminal episode: its stored reward, no bootstrap.
  tr = label_transition(spec, {&ep, 5}, ep.goal, false, ReturnParams{1, 0.5});
  EXPECT_DOUBLE_EQ(tr.reward, -6.0);
  EXPECT_DOUBLE_EQ(tr.bootstrap, 0.0);
  // Relabelled: the spec's sparse reward of the achieved goal, not the stored one.
  tr = label_transition(spec, {&ep, 1}, Eigen::VectorXd::Constant(1, 2.0), true, ReturnParams{1, 0.5});
  EXPECT_DOUBLE_EQ(tr.reward, 1.0);
}

// A last state that may not count (a step into contact) is never a goal: no reward under any
// goal, and HER never picks it.
TEST(HindsightRelabelTest, ALastStateThatDoesNotCountIsNeverAGoal) {
  const GoalTaskSpec spec = line_spec(true);
  Episode ep = line_episode(6, EpisodeEnd::kTerminal);
  ep.last_state_counts = false;
  // Its own achieved goal, judged on it: 0, and terminal (the episode ended there).
  const RelabelledTransition tr = label_transition(spec, {&ep, 5}, Eigen::VectorXd::Constant(1, 6.0), true);
  EXPECT_EQ(tr.reward, 0.0);
  EXPECT_EQ(tr.bootstrap, 0.0);
  std::mt19937_64 rng(2);
  for (int i = 0; i < 3000; ++i) {
    const int t = i % 6;
    EXPECT_LE(hindsight_index(HerStrategy::kFuture, t, 6, rng, false), 5);
    EXPECT_LE(hindsight_index(HerStrategy::kEpisode, t, 6, rng, false), 5);
    EXPECT_EQ(hindsight_index(HerStrategy::kFinal, t, 6, rng, false), 5);
    const RelabelledTransition r = relabel(spec, {HerStrategy::kFuture, 4}, {&ep, t}, rng);
    EXPECT_NE(r.goal[0], 6.0);
  }
  // The last transition has no future state left to offer: it keeps its own goal.
  EXPECT_EQ(hindsight_index(HerStrategy::kFuture, 5, 6, rng, false), -1);
  for (int i = 0; i < 100; ++i) EXPECT_FALSE(relabel(spec, {HerStrategy::kFuture, 1000}, {&ep, 5}, rng).relabelled);
}

TEST(HindsightRelabelTest, ParsesStrategyNames) {
  EXPECT_EQ(parse_her_strategy("future"), HerStrategy::kFuture);
  EXPECT_EQ(parse_her_strategy("final"), HerStrategy::kFinal);
  EXPECT_THROW((void)parse_her_strategy("end"), std::invalid_argument);
}

}  // namespace
}  // namespace perch::training
