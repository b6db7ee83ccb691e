#include "training/replay_buffer.h"

#include <map>

#include <gtest/gtest.h>

namespace perch::training {
namespace {

// An episode of `length` transitions whose features carry (tag, t) so samples can be traced.
Episode tagged_episode(int tag, int length) {
  Episode ep;
  ep.features.resize(2, length + 1);
  ep.achieved_goal.resize(1, length + 1);
  for (int t = 0; t <= length; ++t) {
    ep.features.col(t) << tag, t;
    ep.achieved_goal(0, t) = t;
  }
  ep.action = Eigen::MatrixXd::Zero(1, length);
  ep.goal = Eigen::VectorXd::Constant(1, 100.0);
  return ep;
}

TEST(ReplayBufferTest, MainBufferEvictsWholeOldestEpisodes) {
  ReplayBuffer buffer(10, /*overwrite=*/true);
  ASSERT_TRUE(buffer.add(tagged_episode(0, 4)));
  ASSERT_TRUE(buffer.add(tagged_episode(1, 4)));
  EXPECT_EQ(buffer.size(), 8);
  // 8 + 4 > 10: episode 0 goes, the others stay whole.
  ASSERT_TRUE(buffer.add(tagged_episode(2, 4)));
  EXPECT_EQ(buffer.size(), 8);
  EXPECT_EQ(buffer.episodes(), 2);
  EXPECT_EQ(buffer.episode(0).features(0, 0), 1);
  EXPECT_EQ(buffer.episode(1).features(0, 0), 2);
  EXPECT_EQ(buffer.total_added(), 12);
}

TEST(ReplayBufferTest, DemoBufferSurvivesOverflowOfTheMainBuffer) {
  ReplayBuffer main(20, /*overwrite=*/true);
  ReplayBuffer demos(10, /*overwrite=*/false);
  ASSERT_TRUE(demos.add(tagged_episode(-1, 5)));
  ASSERT_TRUE(demos.add(tagged_episode(-2, 5)));
  // Full: a further demo is refused, the stored ones are kept.
  EXPECT_FALSE(demos.add(tagged_episode(-3, 1)));
  for (int i = 0; i < 50; ++i) ASSERT_TRUE(main.add(tagged_episode(i, 3)));
  EXPECT_LE(main.size(), 20);
  EXPECT_EQ(main.episode(0).features(0, 0), 44);  // only the newest six 3-step episodes remain
  ASSERT_EQ(demos.episodes(), 2);
  EXPECT_EQ(demos.episode(0).features(0, 0), -1);
  EXPECT_EQ(demos.episode(1).features(0, 0), -2);
  EXPECT_EQ(demos.size(), 10);
}

TEST(ReplayBufferTest, SamplingIsUniformOverStoredTransitions) {
  ReplayBuffer buffer(100, true);
  ASSERT_TRUE(buffer.add(tagged_episode(0, 1)));
  ASSERT_TRUE(buffer.add(tagged_episode(1, 3)));
  std::mt19937_64 rng(7);
  std::map<std::pair<int, int>, int> counts;
  const int n = 40000;
  for (int i = 0; i < n; ++i) {
    const TransitionRef r = buffer.sample(rng);
    ASSERT_GE(r.t, 0);
    ASSERT_LT(r.t, r.episode->length());
    ++counts[{static_cast<int>(r.episode->features(0, 0)), r.t}];
  }
  ASSERT_EQ(counts.size(), 4u);
  for (const auto& [key, c] : counts) EXPECT_NEAR(c / double(n), 0.25, 0.01);
}

TEST(ReplayBufferTest, RejectsBadCapacity) { EXPECT_THROW(ReplayBuffer(0, true), std::invalid_argument); }

}  // namespace
}  // namespace perch::training
