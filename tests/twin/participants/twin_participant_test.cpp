// The twin and control participants across processes (design.md §6):
//   - a seeded lockstep episode over DDS is bit-identical to the same episode run in-process
//     (control/closed_loop.h, one physics step per setpoint);
//   - two twin sets stream every step to one collector exactly once;
//   - malformed rotor commands and drone states are rejected with a logged reason, no crash;
//   - observed_state is drone_state through μ's observation channel (noise and latency).
#include "twin/participants/twin_participant.h"

#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "control/closed_loop.h"
#include "perch_msgs/DroneStatePubSubTypes.h"
#include "perch_msgs/RotorCommandPubSubTypes.h"
#include "physics/airframe.h"
#include "physics/observation_model.h"
#include "tests/twin/participants/participant_test_support.h"
#include "twin/dds/dds_convert.h"
#include "twin/dds/dds_names.h"
#include "twin/dds/episode_stream.h"
#include "twin/participants/twin_state_publisher.h"

namespace perch::twin {
namespace {

using namespace std::chrono_literals;
namespace msg = perch_msgs::msg::dds_;

std::vector<CollectedEpisode> collect(EpisodeCollector& c, std::size_t want, std::chrono::seconds timeout) {
  std::vector<CollectedEpisode> all;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (all.size() < want && std::chrono::steady_clock::now() < deadline) {
    for (auto& e : c.poll(100ms)) all.push_back(std::move(e));
  }
  return all;
}

TEST(TwinParticipant, LockstepEpisodeIsBitIdenticalToInProcess) {
  constexpr std::uint64_t kSeed = 42;
  DdsParticipant trainer({test::test_domain_id(), "test_trainer"});
  EpisodeCollector collector(trainer, {"lk"});
  auto control = test::start_perch({"control", "--ns", "lk"});
  auto twin =
      test::start_perch({"twin", "--ns", "lk", "--episodes", "1", "--seed", std::to_string(kSeed), "--randomize",
                         "--time-limit", "1.2", "--start", "0.1,0.3,2.2", "--expect-trainers", "1"});
  const auto episodes = collect(collector, 1, 40s);
  const auto rc = twin->wait_for(10s);
  ASSERT_EQ(episodes.size(), 1u) << twin->drain_output() << control->drain_output();
  ASSERT_TRUE(rc.has_value());
  EXPECT_EQ(*rc, 0);
  const CollectedEpisode& dds = episodes[0];

  // The same episode in-process: same airframe, gains, μ from the same seed, same start, and the
  // landing point as a held position setpoint, one physics step per setpoint.
  const physics::Airframe airframe = physics::load_airframe_by_name("x500");
  physics::TwinOptions twin_options;
  twin_options.time_limit_s = 1.2;
  control::ClosedLoopOptions loop_options;
  loop_options.physics_steps_per_policy_step = 1;
  control::ClosedLoop loop(airframe, physics::SceneParams{}, control::load_controller_params_by_name("x500"),
                           loop_options, twin_options);
  std::mt19937_64 rng(kSeed);
  const physics::DynamicsParams mu = physics::draw_dynamics(physics::RandomizationRanges{}, rng);
  physics::RigidBodyState s0;
  s0.p_WB_W = {0.1, 0.3, 2.2};
  loop.reset(s0, mu);
  control::PositionSetpoint sp;
  sp.p_des_W = physics::landing_point_W(loop.twin().nominal_airframe(), loop.twin().plate());
  ASSERT_EQ(dds.started.mu().size(), mu.to_vector().size());
  for (std::size_t i = 0; i < mu.to_vector().size(); ++i) EXPECT_EQ(dds.started.mu()[i], mu.to_vector()[i]);

  ASSERT_GT(dds.steps.size(), 100u);
  for (std::size_t k = 0; k < dds.steps.size(); ++k) {
    const EpisodeStepMsg& m = dds.steps[k];
    const physics::RigidBodyState& s = loop.twin().state();
    ASSERT_EQ(m.step(), k);
    // Exact equality: doubles travel as doubles, the same code runs in the same order.
    for (int i = 0; i < 3; ++i) {
      ASSERT_EQ(m.p_WB_W()[i], s.p_WB_W[i]) << "step " << k;
      ASSERT_EQ(m.v_WB_W()[i], s.v_WB_W[i]) << "step " << k;
      ASSERT_EQ(m.w_WB_B()[i], s.w_WB_B[i]) << "step " << k;
    }
    ASSERT_EQ(m.q_WB()[0], s.q_WB.w()) << "step " << k;
    ASSERT_EQ(m.q_WB()[3], s.q_WB.z()) << "step " << k;
    const control::PolicyStepRecord r = loop.step(sp);
    ASSERT_EQ(m.rotor_speed_cmd_radps().size(), static_cast<std::size_t>(r.rotor_speed_cmd_radps.size()));
    for (std::size_t i = 0; i < m.rotor_speed_cmd_radps().size(); ++i) {
      ASSERT_EQ(m.rotor_speed_cmd_radps()[i], r.rotor_speed_cmd_radps[static_cast<Eigen::Index>(i)]) << "step " << k;
    }
  }
  EXPECT_EQ(dds.finished.step_count(), loop.twin().step_index());
  const auto outcome = loop.twin().judge().outcome;
  EXPECT_EQ(dds.finished.outcome(), outcome == physics::Outcome::kInFlight ? "timeout" : physics::to_string(outcome));
}

TEST(TwinParticipant, TwoTwinSetsStreamEveryStepExactlyOnce) {
  DdsParticipant trainer({test::test_domain_id(), "test_trainer"});
  EpisodeCollector collector(trainer, {"set0", "set1"});
  std::vector<std::unique_ptr<ChildProcess>> procs;
  for (const char* ns : {"set0", "set1"}) {
    procs.push_back(test::start_perch({"control", "--ns", ns}));
    procs.push_back(
        test::start_perch({"twin", "--ns", ns, "--episodes", "2", "--time-limit", "0.4", "--expect-trainers", "1"}));
  }
  const auto episodes = collect(collector, 4, 30s);
  std::string got;
  for (const auto& e : episodes) got += e.twin_ns + "#" + std::to_string(e.episode_id) + " ";
  ASSERT_EQ(episodes.size(), 4u) << "got " << got << "; accepted steps " << collector.stats().steps_accepted
                                 << " malformed " << collector.stats().malformed << " incomplete "
                                 << collector.stats().incomplete_episodes << "\n"
                                 << procs[1]->drain_output() << procs[3]->drain_output();
  std::map<std::string, int> per_set;
  for (const auto& e : episodes) {
    ++per_set[e.twin_ns];
    EXPECT_EQ(e.finished.step_count(), 200u);  // 0.4 s / 2 ms
    ASSERT_EQ(e.steps.size(), e.finished.step_count());
    for (std::size_t k = 0; k < e.steps.size(); ++k) ASSERT_EQ(e.steps[k].step(), k);
  }
  EXPECT_EQ(per_set["set0"], 2);
  EXPECT_EQ(per_set["set1"], 2);
  EXPECT_EQ(collector.stats().steps_accepted, 800u);
  EXPECT_EQ(collector.stats().duplicate_steps + collector.stats().missing_steps + collector.stats().malformed, 0u);
  for (std::size_t i = 1; i < procs.size(); i += 2) EXPECT_EQ(procs[i]->wait_for(10s), std::optional<int>(0));
}

// The test plays the control participant and sends bad commands: the twin rejects each with a
// logged reason and keeps waiting for the good command of step 0.
// The test plays control (hover commands) and reads both state topics: observed_state is the
// truth of drone_state through physics::ObservationModel with the episode's μ, exactly.
TEST(TwinParticipant, ObservedStateIsTheTruthThroughTheObservationChannelOfMu) {
  std::uint64_t seed = 1;
  physics::DynamicsParams mu;
  for (;; ++seed) {  // a seed whose μ is at least 3 physics steps late
    std::mt19937_64 rng(seed);
    mu = physics::draw_dynamics(physics::RandomizationRanges{}, rng);
    if (mu.latency_steps >= 3) break;
  }
  DdsParticipant fake({test::test_domain_id(), "fake_control_obs"});
  DdsReader<msg::DroneState_PubSubType> truth(fake, set_topic("obs", kDroneStateTopic), "flight_reader");
  DdsReader<msg::DroneState_PubSubType> seen(fake, set_topic("obs", kObservedStateTopic), "flight_reader");
  DdsWriter<msg::RotorCommand_PubSubType> commands(fake, set_topic("obs", kRotorCommandTopic), "flight_writer");
  auto twin = test::start_perch({"twin", "--ns", "obs", "--episodes", "1", "--seed", std::to_string(seed),
                                 "--randomize", "--time-limit", "0.04", "--no-stream", "--expect-readers", "2"});
  DdsWaiter waiter;
  waiter.attach(truth.data_condition());
  waiter.attach(seen.data_condition());
  // The next state of step `min_step` or later: the twin's handshake re-sends state 0 until the
  // first command arrives (twin_participant.cpp), and this fake control answers it once.
  const auto take = [&](DdsReader<msg::DroneState_PubSubType>& r, DroneStateMsg& s, std::chrono::milliseconds t,
                        std::uint64_t min_step) {
    const auto deadline = std::chrono::steady_clock::now() + t;
    while (std::chrono::steady_clock::now() < deadline) {
      while (r.take(s) == TakeResult::kSample) {
        if (s.step() >= min_step) return true;
      }
      (void)waiter.wait(20ms);
    }
    return false;
  };
  std::vector<DroneStateMsg> truths, seens;
  DroneStateMsg s;
  ASSERT_TRUE(take(truth, s, 20s, 0)) << twin->drain_output();
  ASSERT_TRUE(test::eventually([&] { return commands.matched_readers() > 0; }, 5s));
  RotorCommandMsg c;
  c.episode_id(s.episode_id());
  c.rotor_speed_radps(s.rotor_speed_radps());
  for (;;) {
    truths.push_back(s);
    DroneStateMsg o;
    ASSERT_TRUE(take(seen, o, 5s, s.step())) << "step " << s.step();
    seens.push_back(o);
    c.step(s.step());
    ASSERT_TRUE(commands.write(c));
    if (!take(truth, s, 2s, s.step() + 1)) break;  // the twin ended its 40 ms episode
  }
  ASSERT_EQ(twin->wait_for(10s), std::optional<int>(0));
  ASSERT_GE(truths.size(), 15u);

  physics::ObservationModel model;
  model.reset(mu, body_state(truths[0]));
  std::mt19937_64 rng(observation_seed_of_episode(seed));
  double largest_error = 0.0;
  for (std::size_t k = 0; k < truths.size(); ++k) {
    ASSERT_EQ(seens[k].step(), truths[k].step());
    const physics::RigidBodyState expected = k == 0 ? body_state(truths[0]) : model.observe(body_state(truths[k]), rng);
    const physics::RigidBodyState got = body_state(seens[k]);
    EXPECT_EQ(got.p_WB_W, expected.p_WB_W) << "step " << k;
    EXPECT_EQ(got.v_WB_W, expected.v_WB_W) << "step " << k;
    EXPECT_EQ(got.w_WB_B, expected.w_WB_B) << "step " << k;
    largest_error = std::max(largest_error, (got.p_WB_W - body_state(truths[k]).p_WB_W).norm());
  }
  EXPECT_GT(largest_error, 0.0) << "the observation is the truth: the check would have no teeth";
}

TEST(TwinParticipant, MalformedCommandsAreRejectedWithAReason) {
  DdsParticipant fake({test::test_domain_id(), "fake_control"});
  DdsReader<msg::DroneState_PubSubType> states(fake, set_topic("bad", kDroneStateTopic), "flight_reader");
  DdsWriter<msg::RotorCommand_PubSubType> commands(fake, set_topic("bad", kRotorCommandTopic), "flight_writer");
  auto twin = test::start_perch({"twin", "--ns", "bad", "--episodes", "1", "--time-limit", "0.01", "--no-stream"});
  DdsWaiter waiter;
  waiter.attach(states.data_condition());
  DroneStateMsg s;
  // The next step's state; the twin's handshake re-sends of state 0 (twin_participant.cpp) are
  // skipped, as control skips them.
  std::optional<std::uint64_t> last_step;
  const auto next_state = [&](std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      while (states.take(s) == TakeResult::kSample) {
        if (last_step && s.step() <= *last_step) continue;
        last_step = s.step();
        return true;
      }
      (void)waiter.wait(50ms);
    }
    return false;
  };
  ASSERT_TRUE(next_state(20s)) << twin->drain_output();
  ASSERT_EQ(s.step(), 0u);
  ASSERT_TRUE(test::eventually([&] { return commands.matched_readers() > 0; }, 5s));
  const std::vector<double> hover = s.rotor_speed_radps();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  RotorCommandMsg c;
  c.episode_id(s.episode_id());
  c.step(0);
  c.rotor_speed_radps({nan, hover[1], hover[2], hover[3]});
  ASSERT_TRUE(commands.write(c));
  c.rotor_speed_radps(hover);
  c.step(5);
  ASSERT_TRUE(commands.write(c));
  c.step(0);
  c.episode_id(s.episode_id() + 7);
  ASSERT_TRUE(commands.write(c));
  c.episode_id(s.episode_id());
  c.rotor_speed_radps({hover[0], hover[1]});
  ASSERT_TRUE(commands.write(c));
  EXPECT_FALSE(next_state(300ms)) << "the twin stepped on a bad command";
  c.rotor_speed_radps(hover);
  ASSERT_TRUE(commands.write(c));
  ASSERT_TRUE(next_state(5s));
  EXPECT_EQ(s.step(), 1u);
  // At step 1: an exact copy of the accepted step-0 command (a handshake re-send) is dropped
  // silently; a different one for step 0 is rejected with its reason (once: the count below).
  c.step(0);
  ASSERT_TRUE(commands.write(c));
  c.rotor_speed_radps({hover[0] + 1.0, hover[1], hover[2], hover[3]});
  ASSERT_TRUE(commands.write(c));
  c.rotor_speed_radps(hover);
  // Answer the remaining steps until the twin ends its 10 ms episode.
  for (std::uint64_t k = 1; k < 5; ++k) {
    c.step(s.step());
    ASSERT_TRUE(commands.write(c));
    if (!next_state(2s)) break;
  }
  ASSERT_EQ(twin->wait_for(10s), std::optional<int>(0));
  const std::string log = twin->drain_output();
  EXPECT_NE(log.find("rotor_speed_radps[0] is nan"), std::string::npos) << log;
  EXPECT_NE(log.find("rotor_command for step 5, expected 0"), std::string::npos) << log;
  EXPECT_NE(log.find("while running episode"), std::string::npos) << log;
  EXPECT_NE(log.find("has 2 entries, the airframe has 4 rotors"), std::string::npos) << log;
  std::size_t step0_rejects = 0;
  for (auto at = log.find("rotor_command for step 0, expected 1"); at != std::string::npos;
       at = log.find("rotor_command for step 0, expected 1", at + 1)) {
    ++step0_rejects;
  }
  EXPECT_EQ(step0_rejects, 1u) << log;
}

// The test plays the twin: a NaN state and a denormalized quaternion get no command.
TEST(ControlParticipant, MalformedStatesAreRejectedWithAReason) {
  DdsParticipant fake({test::test_domain_id(), "fake_twin"});
  DdsWriter<msg::DroneState_PubSubType> states(fake, set_topic("badc", kDroneStateTopic), "flight_writer");
  DdsReader<msg::RotorCommand_PubSubType> commands(fake, set_topic("badc", kRotorCommandTopic), "flight_reader");
  auto control = test::start_perch({"control", "--ns", "badc", "--setpoint", "policy"});
  ASSERT_TRUE(test::eventually([&] { return states.matched_readers() > 0 && commands.matched_writers() > 0; }, 20s));
  DroneStateMsg s;
  s.episode_id(1);
  s.q_WB({1.0, 0.0, 0.0, 0.0});
  s.p_WB_W({0.0, 0.0, 1.0});
  s.rotor_speed_radps({400.0, 400.0, 400.0, 400.0});
  s.v_WB_W({std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0});
  ASSERT_TRUE(states.write(s));
  s.v_WB_W({0.0, 0.0, 0.0});
  s.q_WB({2.0, 0.0, 0.0, 0.0});
  ASSERT_TRUE(states.write(s));
  RotorCommandMsg c;
  EXPECT_FALSE(test::eventually([&] { return commands.take(c) == TakeResult::kSample; }, 500ms));
  control->terminate();
  const std::string log = control->drain_output();
  EXPECT_NE(log.find("v_WB_W[0] is nan"), std::string::npos) << log;
  EXPECT_NE(log.find("q_WB has norm 2"), std::string::npos) << log;
}

// Options: a hold-after <= 0 is refused; in real time one within two wall periods of the physics
// step too (it would hold at every step), unless it is no hold at all (>= the command timeout).
TEST(TwinParticipantOptions, HoldAfterMustBePositiveAndLongerThanTwoWallPeriods) {
  const auto refused = [](const TwinParticipantOptions& o, const std::string& why) {
    try {
      o.validate();
      return testing::AssertionFailure() << "hold-after " << o.hold_after_s << " accepted";
    } catch (const std::invalid_argument& e) {
      if (std::string(e.what()).find(why) != std::string::npos) return testing::AssertionSuccess();
      return testing::AssertionFailure() << e.what();
    }
  };
  TwinParticipantOptions o;
  o.command_timeout_s = 0.01;  // below the 20 ms default: no hold, valid
  EXPECT_NO_THROW(o.validate());
  o.hold_after_s = 0.0;
  EXPECT_TRUE(refused(o, "hold-after must be > 0 s"));
  o.clock = TwinClock::kRealtime;
  o.command_timeout_s = 0.1;
  o.hold_after_s = 0.02;
  o.realtime_rate = 1.0;  // 2 ms periods
  EXPECT_NO_THROW(o.validate());
  o.realtime_rate = 0.1;  // 20 ms periods: a hold at every step
  EXPECT_TRUE(refused(o, "hold-after must exceed two wall periods"));
  o.hold_after_s = 0.1;  // = the timeout: no hold
  EXPECT_NO_THROW(o.validate());
}

// Learning episodes are the task's: without one they are refused, naming the options that give it.
TEST(TwinParticipantOptions, LearningEpisodesNeedTheTask) {
  TwinParticipantOptions o;
  o.learning_episodes = true;
  try {
    o.validate();
    ADD_FAILURE() << "learning episodes without a task accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--learning-episodes needs the task (--task-config"), std::string::npos)
        << e.what();
  }
  o.with_task(training::TaskConfig{});
  EXPECT_NO_THROW(o.validate());
}

}  // namespace
}  // namespace perch::twin
