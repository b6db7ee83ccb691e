// Episode streaming over a real DDS domain (in one process, two participants standing for two
// twin sets): every published step reaches the collector exactly once and in order, and
// malformed samples (NaN state, unknown namespace, duplicates) are rejected and counted.
#include "twin/dds/episode_stream.h"

#include <cmath>
#include <limits>

#include <thread>

#include <gtest/gtest.h>

#include "tests/twin/dds/dds_test_support.h"

namespace perch::twin {
namespace {

using namespace std::chrono_literals;

EpisodeStepMsg make_step(std::uint64_t episode, std::uint64_t k) {
  EpisodeStepMsg s;
  s.episode_id(episode);
  s.step(k);
  s.time_s(0.002 * static_cast<double>(k));
  s.p_WB_W({0.0, 1.0 + 1e-3 * static_cast<double>(k), 2.0});
  s.q_WB({1.0, 0.0, 0.0, 0.0});
  s.rotor_speed_cmd_radps({400.0, 400.0, 400.0, 400.0});
  return s;
}

EpisodeEventMsg make_end(std::uint64_t episode, std::uint64_t n) {
  EpisodeEventMsg e;
  e.episode_id(episode);
  e.step_count(n);
  e.outcome("timeout");
  return e;
}

// Publishes `episodes` episodes of `steps` steps each.
void publish_episodes(EpisodeStreamWriter& w, std::uint64_t first_id, int episodes, int steps) {
  for (int e = 0; e < episodes; ++e) {
    const std::uint64_t id = first_id + static_cast<std::uint64_t>(e);
    ASSERT_TRUE(w.publish_start(id, 1000 + id, {"mass_scale"}, {1.0}));
    for (int k = 0; k < steps; ++k) {
      auto s = make_step(id, static_cast<std::uint64_t>(k));
      ASSERT_TRUE(w.publish_step(s));
    }
    auto end = make_end(id, static_cast<std::uint64_t>(steps));
    ASSERT_TRUE(w.publish_end(end));
  }
}

std::vector<CollectedEpisode> collect(EpisodeCollector& c, std::size_t want, std::chrono::seconds timeout) {
  std::vector<CollectedEpisode> all;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (all.size() < want && std::chrono::steady_clock::now() < deadline) {
    for (auto& e : c.poll(100ms)) all.push_back(std::move(e));
  }
  return all;
}

TEST(EpisodeStream, TwoTwinSetsEveryStepExactlyOnce) {
  DdsParticipant trainer({test::test_domain_id(), "trainer"});
  DdsParticipant set0({test::test_domain_id(), "twin0"});
  DdsParticipant set1({test::test_domain_id(), "twin1"});
  EpisodeCollector collector(trainer, {"twin0", "twin1"});
  EpisodeStreamWriter w0(set0, "twin0");
  EpisodeStreamWriter w1(set1, "twin1");
  ASSERT_TRUE(test::eventually([&] { return w0.matched_trainers() == 1 && w1.matched_trainers() == 1; }, 5s));

  constexpr int kEpisodes = 3, kSteps = 500;
  publish_episodes(w0, 1, kEpisodes, kSteps);
  publish_episodes(w1, 1, kEpisodes, kSteps);

  const auto episodes = collect(collector, 2 * kEpisodes, 10s);
  ASSERT_EQ(episodes.size(), 2u * kEpisodes);
  std::set<std::pair<std::string, std::uint64_t>> seen;
  for (const auto& e : episodes) {
    EXPECT_TRUE(seen.insert({e.twin_ns, e.episode_id}).second) << "episode handed out twice";
    ASSERT_EQ(e.steps.size(), static_cast<std::size_t>(kSteps));
    for (std::size_t k = 0; k < e.steps.size(); ++k) {
      ASSERT_EQ(e.steps[k].step(), k);
      EXPECT_EQ(e.steps[k].twin_ns(), e.twin_ns);
      EXPECT_EQ(e.steps[k].p_WB_W()[1], 1.0 + 1e-3 * static_cast<double>(k));
    }
    EXPECT_EQ(e.started.seed(), 1000 + e.episode_id);
    EXPECT_EQ(e.finished.outcome(), "timeout");
  }
  EXPECT_EQ(collector.stats().steps_accepted, 2u * kEpisodes * kSteps);
  EXPECT_EQ(collector.stats().duplicate_steps, 0u);
  EXPECT_EQ(collector.stats().missing_steps, 0u);
  // Nothing more arrives: no episode is handed out twice.
  EXPECT_TRUE(collector.poll(200ms).empty());
}

TEST(EpisodeStream, MalformedSamplesAreRejectedAndCounted) {
  DdsParticipant trainer({test::test_domain_id(), "trainer"});
  DdsParticipant set0({test::test_domain_id(), "twin0"});
  EpisodeCollector collector(trainer, {"twin0"});
  EpisodeStreamWriter good(set0, "twin0");
  EpisodeStreamWriter stranger(set0, "twin9");
  ASSERT_TRUE(test::eventually([&] { return good.matched_trainers() == 1; }, 5s));

  ASSERT_TRUE(good.publish_start(7, 7, {}, {}));
  for (std::uint64_t k : {0, 1, 1, 2}) {  // step 1 twice: a duplicate
    auto s = make_step(7, k);
    ASSERT_TRUE(good.publish_step(s));
  }
  auto nan_step = make_step(7, 3);
  nan_step.v_WB_W({std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0});
  ASSERT_TRUE(good.publish_step(nan_step));
  auto foreign = make_step(7, 3);
  ASSERT_TRUE(stranger.publish_step(foreign));
  auto s3 = make_step(7, 3);
  ASSERT_TRUE(good.publish_step(s3));
  auto end = make_end(7, 4);
  ASSERT_TRUE(good.publish_end(end));

  const auto episodes = collect(collector, 1, 5s);
  ASSERT_EQ(episodes.size(), 1u);
  EXPECT_EQ(episodes[0].steps.size(), 4u);
  EXPECT_EQ(collector.stats().duplicate_steps, 1u);
  EXPECT_EQ(collector.stats().malformed, 1u);
  EXPECT_EQ(collector.stats().unknown_namespace, 1u);
}

TEST(EpisodeStream, GapMakesTheEpisodeIncomplete) {
  DdsParticipant trainer({test::test_domain_id(), "trainer"});
  DdsParticipant set0({test::test_domain_id(), "twin0"});
  EpisodeCollector collector(trainer);
  EpisodeStreamWriter w(set0, "twin0");
  ASSERT_TRUE(test::eventually([&] { return w.matched_trainers() == 1; }, 5s));
  ASSERT_TRUE(w.publish_start(3, 3, {}, {}));
  for (std::uint64_t k : {0, 1, 3}) {
    auto s = make_step(3, k);
    ASSERT_TRUE(w.publish_step(s));
  }
  auto end = make_end(3, 4);
  ASSERT_TRUE(w.publish_end(end));
  ASSERT_TRUE(test::eventually(
      [&] {
        (void)collector.poll(10ms);
        return collector.stats().incomplete_episodes == 1;
      },
      5s));
  EXPECT_EQ(collector.stats().missing_steps, 1u);
  EXPECT_EQ(collector.stats().episodes_completed, 0u);
}

// Given an episode whose FINISHED event is taken before a step that reveals a gap (events and
// steps travel on separate topics, so this order happens under load), when the gap arrives, then
// the episode is dropped as incomplete at once; it used to stay pending for ever (no later step
// touches a corrupt episode), and dds_train_test counted one incomplete episode too few.
TEST(EpisodeStream, AGapAfterTheEndEventStillDropsTheEpisode) {
  DdsParticipant trainer({test::test_domain_id(), "trainer"});
  DdsParticipant set0({test::test_domain_id(), "twin0"});
  EpisodeCollector collector(trainer);
  EpisodeStreamWriter w(set0, "twin0");
  ASSERT_TRUE(test::eventually([&] { return w.matched_trainers() == 1; }, 5s));
  ASSERT_TRUE(w.publish_start(5, 5, {}, {}));
  for (std::uint64_t k : {0, 1}) {
    auto s = make_step(5, k);
    ASSERT_TRUE(w.publish_step(s));
  }
  auto end = make_end(5, 4);
  ASSERT_TRUE(w.publish_end(end));
  ASSERT_TRUE(test::eventually(
      [&] {
        (void)collector.poll(10ms);
        return collector.stats().steps_accepted == 2;
      },
      5s));
  std::this_thread::sleep_for(100ms);
  (void)collector.poll(10ms);  // the end event is taken by now: the episode waits for steps 2 and 3
  EXPECT_EQ(collector.stats().incomplete_episodes, 0u);
  auto gap = make_step(5, 3);
  ASSERT_TRUE(w.publish_step(gap));
  ASSERT_TRUE(test::eventually(
      [&] {
        (void)collector.poll(10ms);
        return collector.stats().incomplete_episodes == 1;
      },
      5s))
      << "the episode stayed pending after its gap";
  EXPECT_EQ(collector.stats().missing_steps, 1u);
}

// Polls `collector` until it counts `n` partial episodes (10 s at most).
bool polled_until_partial(EpisodeCollector& collector, std::uint64_t n) {
  return test::eventually(
      [&] {
        (void)collector.poll(50ms);
        return collector.stats().partial_episodes == n;
      },
      10s);
}

// Publishes episode `id` up to step `steps` − 1 and stops there: what a set killed mid-episode
// leaves behind (no FINISHED).
void publish_partial(EpisodeStreamWriter& w, std::uint64_t id, int steps) {
  ASSERT_TRUE(w.publish_start(id, 1000 + id, {"mass_scale"}, {1.0}));
  for (int k = 0; k < steps; ++k) {
    auto s = make_step(id, static_cast<std::uint64_t>(k));
    ASSERT_TRUE(w.publish_step(s));
  }
}

// Given a set that left mid-episode (its participant deleted: what the lease expiry of a killed
// one does, sooner), when the collector notices its writers unmatched, then that partial
// episode is dropped and counted, the finished one before it was handed out, and nothing stays
// pending.
TEST(EpisodeStream, APartialEpisodeOfASetThatLeftIsDroppedAndCounted) {
  DdsParticipant trainer({test::test_domain_id(), "trainer"});
  EpisodeCollector collector(trainer, {"twin0"});
  {
    DdsParticipant set0({test::test_domain_id(), "twin0"});
    EpisodeStreamWriter w(set0, "twin0");
    ASSERT_TRUE(test::eventually([&] { return w.matched_trainers() == 1; }, 5s));
    publish_episodes(w, 1, 1, 100);
    publish_partial(w, 2, 40);
    ASSERT_TRUE(w.wait_delivered(5000ms));
  }
  const auto episodes = collect(collector, 1, 10s);
  ASSERT_EQ(episodes.size(), 1u);
  EXPECT_EQ(episodes[0].episode_id, 1u);
  ASSERT_TRUE(polled_until_partial(collector, 1));
  EXPECT_EQ(collector.stats().incomplete_episodes, 0u);
  EXPECT_EQ(collector.stats().steps_accepted, 140u);
  EXPECT_EQ(collector.cursors().begin()->second, 2u);  // done with both (one handed out, one dropped)
}

// Given a set whose writers unmatched mid-episode but whose participant was not gone (what a
// trainer or link stalled past the 3 s lease looks like: the kill campaign's trainer stops), when
// the same source's next step and the episode's end arrive after the drop, then the episode is
// taken back and handed out whole, and no longer counted as partial.
TEST(EpisodeStream, AnEpisodeDroppedForALeftSourceIsTakenBackWhenItsNextStepComes) {
  DdsParticipant trainer({test::test_domain_id(), "trainer"});
  EpisodeCollector collector(trainer, {"twin0"});
  DdsParticipant set0({test::test_domain_id(), "twin0"});
  {
    EpisodeStreamWriter w(set0, "twin0");
    ASSERT_TRUE(test::eventually([&] { return w.matched_trainers() == 1; }, 5s));
    publish_partial(w, 1, 40);
    ASSERT_TRUE(w.wait_delivered(5000ms));
  }  // its writers gone: the collector drops episode 1
  ASSERT_TRUE(polled_until_partial(collector, 1));
  EpisodeStreamWriter again(set0, "twin0");  // the same participant: the same source
  ASSERT_TRUE(test::eventually([&] { return again.matched_trainers() == 1; }, 5s));
  for (int k = 40; k < 100; ++k) {
    auto step = make_step(1, static_cast<std::uint64_t>(k));
    ASSERT_TRUE(again.publish_step(step));
  }
  auto end = make_end(1, 100);
  ASSERT_TRUE(again.publish_end(end));
  const auto episodes = collect(collector, 1, 10s);
  ASSERT_EQ(episodes.size(), 1u);
  EXPECT_EQ(episodes[0].episode_id, 1u);
  ASSERT_EQ(episodes[0].steps.size(), 100u);
  for (std::size_t k = 0; k < 100; ++k) ASSERT_EQ(episodes[0].steps[k].step(), k);
  EXPECT_EQ(collector.stats().partial_episodes, 0u);
  EXPECT_EQ(collector.stats().partial_episodes_taken_back, 1u);
  EXPECT_EQ(collector.stats().duplicate_steps, 0u);
}

// Given a set killed mid-episode 2 and started again under the same namespace (a new
// participant, episodes numbered from 1 again) while the old one's lease has not expired yet,
// then the old partial episode is dropped at the new set's first STARTED, and the new set's
// episodes 1 and 2 are handed out (not taken for repeats of the old ones).
TEST(EpisodeStream, ARestartedSetIsCollectedAgainUnderItsNamespace) {
  DdsParticipant trainer({test::test_domain_id(), "trainer"});
  EpisodeCollector collector(trainer, {"twin0"});
  DdsParticipant old_set({test::test_domain_id(), "twin0_old"});
  EpisodeStreamWriter old_w(old_set, "twin0");
  ASSERT_TRUE(test::eventually([&] { return old_w.matched_trainers() == 1; }, 5s));
  publish_episodes(old_w, 1, 1, 100);
  publish_partial(old_w, 2, 30);
  ASSERT_TRUE(old_w.wait_delivered(5000ms));
  ASSERT_EQ(collect(collector, 1, 10s).size(), 1u);

  DdsParticipant new_set({test::test_domain_id(), "twin0_new"});
  EpisodeStreamWriter new_w(new_set, "twin0");
  ASSERT_TRUE(test::eventually([&] { return new_w.matched_trainers() == 1; }, 5s));
  publish_episodes(new_w, 1, 2, 80);
  const auto again = collect(collector, 2, 10s);
  ASSERT_EQ(again.size(), 2u);
  EXPECT_EQ(again[0].episode_id, 1u);
  EXPECT_EQ(again[1].episode_id, 2u);
  EXPECT_EQ(again[0].steps.size(), 80u);
  EXPECT_EQ(again[1].steps.size(), 80u);  // not the old set's 30 steps of its episode 2
  EXPECT_NE(again[0].source, "");
  EXPECT_EQ(collector.stats().partial_episodes, 1u);
  EXPECT_EQ(collector.stats().duplicate_steps, 0u);
  EXPECT_EQ(collector.stats().malformed, 0u);
  EXPECT_EQ(collector.cursors().size(), 2u);  // two sources under twin0
}

// Given a trainer that learned from episodes 1..3 of a set and was restarted with its cursors
// (a resumed run), when the set's transient-local history delivers 1..3 again and the set then
// flies episode 4, then only episode 4 is handed out.
TEST(EpisodeStream, AResumedCollectorSkipsTheEpisodesOfItsCursors) {
  DdsParticipant set0({test::test_domain_id(), "twin0"});
  EpisodeStreamWriter w(set0, "twin0");
  StreamCursors cursors;
  {
    DdsParticipant trainer({test::test_domain_id(), "trainer"});
    EpisodeCollector first(trainer, {"twin0"});
    ASSERT_TRUE(test::eventually([&] { return w.matched_trainers() == 1; }, 5s));
    publish_episodes(w, 1, 3, 50);
    ASSERT_EQ(collect(first, 3, 10s).size(), 3u);
    cursors = first.cursors();
  }
  ASSERT_EQ(cursors.size(), 1u);
  EXPECT_EQ(cursors.begin()->second, 3u);
  DdsParticipant trainer({test::test_domain_id(), "trainer_resumed"});
  EpisodeCollector resumed(trainer, {"twin0"}, cursors);
  ASSERT_TRUE(test::eventually([&] { return w.matched_trainers() == 1; }, 5s));
  publish_episodes(w, 4, 1, 50);
  const auto episodes = collect(resumed, 1, 10s);
  ASSERT_EQ(episodes.size(), 1u);
  EXPECT_EQ(episodes[0].episode_id, 4u);
  EXPECT_TRUE(resumed.poll(300ms).empty());
  EXPECT_EQ(resumed.stats().already_trained, 3u * (50 + 2));  // 1..3 re-delivered: steps and events
  EXPECT_EQ(resumed.stats().duplicate_steps, 0u);
  EXPECT_EQ(resumed.cursors().begin()->second, 4u);
}

}  // namespace
}  // namespace perch::twin
