// answer_states (twin/participants/state_answering.h) without DDS traffic: in lockstep a repeat
// of a state already answered (the twin's handshake re-send of state 0) is re-sent, not answered
// again; an older episode's state still reaches the answer (which rejects it) and does not move
// the mark; real time answers every state it keeps.
#include "twin/participants/state_answering.h"

#include <cstdint>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <fastdds/dds/core/condition/GuardCondition.hpp>

namespace perch::twin {
namespace {

using Key = std::pair<std::uint64_t, std::uint64_t>;  // (episode, step)

DroneStateMsg state(std::uint64_t episode, std::uint64_t step) {
  DroneStateMsg s;
  s.episode_id(episode);
  s.step(step);
  return s;
}

struct Calls {
  std::vector<Key> answered, resent;
};

// Feeds `arrivals` (one batch per drain) through answer_states; the answer ends the loop (rc 7)
// at the state `last`.
Calls run(bool lockstep, const std::vector<std::vector<Key>>& arrivals, Key last) {
  DdsWaiter waiter;
  eprosima::fastdds::dds::GuardCondition always;
  always.set_trigger_value(true);  // every wait returns at once
  waiter.attach(always);
  ShutdownSignal shutdown;
  std::deque<DroneStateMsg> pending;
  std::size_t batch = 0;
  Calls calls;
  const int rc = answer_states(
      waiter, pending, lockstep, shutdown,
      [&] {
        if (batch < arrivals.size()) {
          for (const Key& k : arrivals[batch]) pending.push_back(state(k.first, k.second));
        }
        ++batch;
        if (batch > arrivals.size() + 2) shutdown.request();  // the test's own bound
      },
      [&](const DroneStateMsg& s) {
        calls.answered.emplace_back(s.episode_id(), s.step());
        return Key{s.episode_id(), s.step()} == last ? 7 : 0;
      },
      [&](const DroneStateMsg& s) { calls.resent.emplace_back(s.episode_id(), s.step()); });
  EXPECT_EQ(rc, 7) << "the loop did not reach the last state";
  return calls;
}

TEST(AnswerStates, LockstepResendsRepeatsInsteadOfAnsweringThemAgain) {
  // Episode 2's state 0 three times (the handshake), an old episode's state between the copies,
  // then steps 1 and 2.
  const Calls c = run(true, {{{2, 0}, {2, 0}}, {{1, 7}, {2, 0}}, {{2, 1}, {2, 2}}}, {2, 2});
  EXPECT_EQ(c.answered, (std::vector<Key>{{2, 0}, {1, 7}, {2, 1}, {2, 2}}));
  EXPECT_EQ(c.resent, (std::vector<Key>{{2, 0}, {2, 0}}));
}

TEST(AnswerStates, ANewEpisodeIsAnsweredFromItsFirstState) {
  const Calls c = run(true, {{{1, 0}, {1, 1}, {2, 0}, {2, 0}, {2, 1}}}, {2, 1});
  EXPECT_EQ(c.answered, (std::vector<Key>{{1, 0}, {1, 1}, {2, 0}, {2, 1}}));
  EXPECT_EQ(c.resent, (std::vector<Key>{{2, 0}}));
}

TEST(AnswerStates, RealTimeAnswersTheNewestStateEveryTimeAndResendsNothing) {
  const Calls c = run(false, {{{1, 0}}, {{1, 0}}, {{1, 3}, {1, 4}}}, {1, 4});
  EXPECT_EQ(c.answered, (std::vector<Key>{{1, 0}, {1, 0}, {1, 4}}));
  EXPECT_TRUE(c.resent.empty());
}

}  // namespace
}  // namespace perch::twin

namespace perch::twin {
namespace {

// A twin killed and started again beside its control and policy numbers its episodes from 1
// again (found by the kill campaign, tests/bench/kill_campaign.py: the restarted twin's state 0
// was taken for a handshake repeat and never answered; the twin aborted after its timeout).
TEST(AnswerStates, LockstepAnswersARestartedTwinsStepZero) {
  const Calls c = run(true, {{{1, 0}, {1, 1}, {1, 2}}, {{1, 0}}, {{1, 1}, {1, 3}}}, {1, 3});
  EXPECT_EQ(c.answered, (std::vector<Key>{{1, 0}, {1, 1}, {1, 2}, {1, 0}, {1, 1}, {1, 3}}));
  EXPECT_TRUE(c.resent.empty());
}

TEST(FollowEpisode, AnEarlierStepOfTheSameEpisodeIsARestartedTwin) {
  RejectLog log("test");
  FollowedEpisode f;
  EXPECT_EQ(follow_episode(state(1, 0), f, true, log), EpisodeChange::kNew);
  EXPECT_EQ(follow_episode(state(1, 1500), f, true, log), EpisodeChange::kSame);
  EXPECT_EQ(follow_episode(state(1, 700), f, true, log), EpisodeChange::kSame) << "lockstep: only step 0 restarts";
  EXPECT_EQ(f.step, 1500u);
  EXPECT_EQ(follow_episode(state(1, 0), f, true, log), EpisodeChange::kNew);
  EXPECT_EQ(f.step, 0u);
  EXPECT_EQ(follow_episode(state(2, 5), f, true, log), EpisodeChange::kNew);
  EXPECT_EQ(follow_episode(state(1, 9), f, true, log), EpisodeChange::kOld);
  // A twin restarted during episode 2 starts its episode 1 at step 0.
  EXPECT_EQ(follow_episode(state(1, 0), f, true, log), EpisodeChange::kNew);
  EXPECT_EQ(f.id, 1u);
  // Real time: the first state seen of a new run may be a later one.
  FollowedEpisode r;
  EXPECT_EQ(follow_episode(state(1, 0), r, false, log), EpisodeChange::kNew);
  EXPECT_EQ(follow_episode(state(1, 1500), r, false, log), EpisodeChange::kSame);
  EXPECT_EQ(follow_episode(state(1, 12), r, false, log), EpisodeChange::kNew);
  EXPECT_EQ(follow_episode(state(1, 13), r, false, log), EpisodeChange::kSame);
}

}  // namespace
}  // namespace perch::twin
