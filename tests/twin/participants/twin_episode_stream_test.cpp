// The twin's episode stream (on a DDS participant of its own): what start / step / end write
// reaches a trainer's collector as one episode with every step, the seed, μ, the goal and the
// outcome; flush() waits for the trainer's acknowledgement.
#include "twin/participants/twin_episode_stream.h"

#include <cmath>

#include <gtest/gtest.h>

#include "tests/twin/dds/dds_test_support.h"

namespace perch::twin {
namespace {

using namespace std::chrono_literals;

TEST(TwinEpisodeStream, AnEpisodeReachesTheTrainerWholeFromItsOwnParticipant) {
  DdsParticipant trainer({test::test_domain_id(), "trainer"});
  EpisodeCollector collector(trainer, {"twin3"});
  TwinEpisodeStream stream(test::test_domain_id(), "twin3");
  ASSERT_TRUE(test::eventually([&] { return stream.matched_trainers() == 1; }, 5s));

  physics::DynamicsParams mu;
  mu.mass_scale = 1.05;
  perch_msgs::msg::dds_::LandingGoal_ goal;
  goal.plate_angle_rad(0.3927);
  goal.p_W({0.0, 0.25, 1.5});
  stream.start(7, 4242, mu, goal, /*perch_commit=*/true, /*observation_seed=*/99);
  constexpr int kSteps = 300;
  DroneStateMsg state;
  state.episode_id(7);
  state.q_WB({1.0, 0.0, 0.0, 0.0});
  RotorCommandMsg cmd;
  cmd.has_action(true);
  cmd.action({0.1, -0.2});
  const Eigen::VectorXd rotors = Eigen::VectorXd::Constant(4, 420.0);
  for (int k = 0; k < kSteps; ++k) {
    state.step(static_cast<std::uint64_t>(k));
    state.p_WB_W({0.0, 0.001 * k, 2.0});
    stream.step(state, rotors, k % 2 == 0 ? &cmd : nullptr);  // odd steps: flown by the twin itself
  }
  physics::JudgeReport judge;
  judge.touchdown_speed_mps = 0.4;
  stream.end(7, kSteps, "landed", judge);
  stream.flush(1);

  std::vector<CollectedEpisode> got;
  for (int i = 0; i < 50 && got.empty(); ++i) got = collector.poll(100ms);
  ASSERT_EQ(got.size(), 1u);
  const CollectedEpisode& e = got[0];
  EXPECT_EQ(e.twin_ns, "twin3");
  EXPECT_EQ(e.episode_id, 7u);
  EXPECT_EQ(e.started.seed(), 4242u);
  EXPECT_EQ(e.started.mu(), mu.to_vector());
  EXPECT_DOUBLE_EQ(e.started.plate_angle_rad(), 0.3927);
  EXPECT_EQ(e.started.goal_p_W()[1], 0.25);
  EXPECT_TRUE(e.started.perch_commit());
  EXPECT_EQ(e.started.observation_seed(), 99u);
  EXPECT_EQ(e.finished.outcome(), "landed");
  EXPECT_DOUBLE_EQ(e.finished.touchdown_speed_mps(), 0.4);
  EXPECT_TRUE(std::isnan(e.finished.tilt_error_rad()));  // the judge had none
  ASSERT_EQ(e.steps.size(), static_cast<std::size_t>(kSteps));
  for (int k = 0; k < kSteps; ++k) {
    const EpisodeStepMsg& s = e.steps[static_cast<std::size_t>(k)];
    EXPECT_EQ(s.p_WB_W()[1], 0.001 * k);
    EXPECT_EQ(s.rotor_speed_cmd_radps()[2], 420.0);
    EXPECT_EQ(s.has_action(), k % 2 == 0) << "step " << k;
  }
  EXPECT_EQ(collector.stats().duplicate_steps, 0u);
  EXPECT_EQ(collector.stats().missing_steps, 0u);
}

}  // namespace
}  // namespace perch::twin
