// The policy participant across processes (design.md §6, issue 6):
//   - twin + control + policy, three processes under lockstep, fly one seeded benchmark episode of
//     the shipped model exactly as the in-process training::run_benchmark_episode does: the same
//     state at every policy tick, the same step count, outcome and final state, bit for bit;
//   - weights over DDS: the wrong architecture, an equal and a lower version, a corrupted blob
//     (and a NaN state) are rejected with a logged reason and no crash; a good newer version is
//     picked up (the setpoints carry it); `perch publish-weights` delivers a file;
//   - `perch launch --policy` flies a set of three (the in-process episode's step count and outcome).
#include "twin/participants/policy_participant.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <regex>
#include <sstream>

#include <gtest/gtest.h>

#include "perch_msgs/DroneStatePubSubTypes.h"
#include "perch_msgs/LandingGoalPubSubTypes.h"
#include "perch_msgs/PolicyWeightsPubSubTypes.h"
#include "perch_msgs/PositionSetpointPubSubTypes.h"
#include "physics/airframe.h"
#include "policy/architectures.h"
#include "policy/network.h"
#include "policy/weight_file.h"
#include "tests/temp_path.h"
#include "tests/twin/participants/participant_test_support.h"
#include "training/landing_benchmark.h"
#include "training/landing_rules.h"
#include "training/landing_task.h"
#include "training/training_config.h"
#include "twin/dds/dds_convert.h"
#include "twin/dds/dds_endpoint.h"
#include "twin/dds/dds_names.h"
#include "twin/dds/episode_stream.h"
#include "twin/dds/policy_weights_message.h"

namespace perch::twin {
namespace {

using namespace std::chrono_literals;
namespace msg = perch_msgs::msg::dds_;

const std::string kWeights = std::string(PERCH_SOURCE_DIR) + "/policy/models/landing_mlp_seed1.pnw";

// Reads a child's output until `pattern` appears or `timeout` passes; all output so far goes to `log`.
bool output_contains(ChildProcess& child, std::string& log, const std::string& needle, std::chrono::seconds timeout) {
  return test::eventually(
      [&] {
        (void)child.read_output(log);
        return log.find(needle) != std::string::npos;
      },
      timeout);
}

// One benchmark episode of `weights` (its own task config) over DDS equals the in-process one.
void expect_dds_episode_equals_in_process(const std::string& weights, const std::string& ns) {
  constexpr std::uint64_t kSeed = 20260106;  // the demo's episode
  const double angle = M_PI / 8.0;
  const training::TaskConfig task = training::task_config_for_weights(weights);

  // In-process: the benchmark episode, with the state at every policy tick.
  training::ActorSnapshot actor;
  actor.params = policy::read_weights(weights, actor.spec);
  training::LandingTask env(task, training::LandingTask::Mode::kBenchmark);
  std::vector<physics::RigidBodyState> tick_states;
  const training::BenchmarkEpisode local = training::run_benchmark_episode(
      env, task, actor, angle, kSeed, [&](const training::LandingTask& t) { tick_states.push_back(t.twin().state()); });
  const physics::RigidBodyState& final_local = env.twin().state();
  const std::uint64_t steps_local = env.twin().step_index();
  const int period = training::physics_steps_per_action(task);

  // Over DDS: three processes, lockstep; this test collects the episode stream.
  DdsParticipant trainer({test::test_domain_id(), "test_trainer"});
  EpisodeCollector collector(trainer, {ns});
  auto policy = test::start_perch({"policy", "--ns", ns, "--weights", weights});
  auto control = test::start_perch({"control", "--ns", ns, "--task-of-weights", weights, "--setpoint", "policy"});
  auto twin = test::start_perch({"twin", "--ns", ns, "--task-of-weights", weights, "--plate-angle", test::exact(angle),
                                 "--seed", std::to_string(kSeed), "--episodes", "1", "--expect-readers", "2",
                                 "--expect-trainers", "1"});
  const std::vector<CollectedEpisode> episodes = test::collect_first_episodes(collector, *twin, 50s);
  const auto rc = twin->wait_for(10s);
  const std::string twin_log = twin->drain_output();
  const std::string peers_log = control->drain_output() + policy->drain_output();
  ASSERT_EQ(episodes.size(), 1u) << twin_log << peers_log;
  ASSERT_TRUE(rc.has_value()) << "the twin did not exit\n" << twin_log << peers_log;
  EXPECT_EQ(*rc, 0) << twin_log << peers_log;
  const CollectedEpisode& dds = episodes[0];
  EXPECT_EQ(dds.started.perch_commit(), task.commit_at_goal) << "a benchmark episode arms the task's commit";

  // Step count and outcome.
  EXPECT_EQ(dds.finished.step_count(), steps_local);
  EXPECT_EQ(dds.finished.outcome().to_string(), physics::to_string(local.report.outcome)) << twin_log;
  // Every policy tick's state, bit for bit (the stream holds state k before command k).
  ASSERT_EQ(dds.steps.size(), steps_local);
  std::size_t ticks_compared = 0;
  for (std::size_t t = 0; t < tick_states.size(); ++t) {
    const std::size_t k = t * static_cast<std::size_t>(period);
    if (k >= dds.steps.size()) break;
    const EpisodeStepMsg& m = dds.steps[k];
    const physics::RigidBodyState& s = tick_states[t];
    for (int i = 0; i < 3; ++i) {
      ASSERT_EQ(m.p_WB_W()[i], s.p_WB_W[i]) << "tick " << t << " (step " << k << ")";
      ASSERT_EQ(m.v_WB_W()[i], s.v_WB_W[i]) << "tick " << t << " (step " << k << ")";
      ASSERT_EQ(m.w_WB_B()[i], s.w_WB_B[i]) << "tick " << t << " (step " << k << ")";
    }
    ASSERT_EQ(m.q_WB()[0], s.q_WB.w()) << "tick " << t;
    ASSERT_EQ(m.q_WB()[1], s.q_WB.x()) << "tick " << t;
    ASSERT_EQ(m.q_WB()[2], s.q_WB.y()) << "tick " << t;
    ASSERT_EQ(m.q_WB()[3], s.q_WB.z()) << "tick " << t;
    ++ticks_compared;
  }
  EXPECT_GT(ticks_compared, 50u);
  // The final state (after the last step, not streamed): the twin logs it in hex.
  const std::regex line(
      "final state p (\\S+) (\\S+) (\\S+) v (\\S+) (\\S+) (\\S+) q (\\S+) (\\S+) (\\S+) (\\S+) w (\\S+) (\\S+) (\\S+)");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(twin_log, m, line)) << twin_log;
  const auto v = [&](int i) { return std::strtod(m[i].str().c_str(), nullptr); };
  EXPECT_EQ(v(1), final_local.p_WB_W.x());
  EXPECT_EQ(v(2), final_local.p_WB_W.y());
  EXPECT_EQ(v(3), final_local.p_WB_W.z());
  EXPECT_EQ(v(4), final_local.v_WB_W.x());
  EXPECT_EQ(v(5), final_local.v_WB_W.y());
  EXPECT_EQ(v(6), final_local.v_WB_W.z());
  EXPECT_EQ(v(7), final_local.q_WB.w());
  EXPECT_EQ(v(8), final_local.q_WB.x());
  EXPECT_EQ(v(9), final_local.q_WB.y());
  EXPECT_EQ(v(10), final_local.q_WB.z());
  EXPECT_EQ(v(11), final_local.w_WB_B.x());
  EXPECT_EQ(v(12), final_local.w_WB_B.y());
  EXPECT_EQ(v(13), final_local.w_WB_B.z());
  std::printf("benchmark episode over DDS: %zu steps, %s, %zu ticks compared\n", dds.steps.size(),
              dds.finished.outcome().c_str(), ticks_compared);
}

TEST(PolicyParticipant, BenchmarkEpisodeOverDdsEqualsInProcess) {
  expect_dds_episode_equals_in_process(kWeights, "pol");
}

// The residual policy under randomized dynamics and μ's observation channel: the policy
// participant reads observed_state (noise and latency drawn as in-process), plans the perching
// demonstrator and adds the actor's correction, bit for bit as LandingTask.
TEST(PolicyParticipant, ResidualPolicyUnderObservationNoiseOverDdsEqualsInProcess) {
  const std::string residual = std::string(PERCH_SOURCE_DIR) + "/policy/models/landing_residual_mlp_seed3.pnw";
  const training::TaskConfig task = training::task_config_for_weights(residual);
  ASSERT_TRUE(task.residual && task.randomize_dynamics);
  const training::TaskEpisodeStart start = training::benchmark_episode_start(task, M_PI / 8.0, 20260106);
  ASSERT_GT(start.mu.latency_steps + start.mu.position_noise_std_m, 0.0) << "this episode has no observation noise";
  expect_dds_episode_equals_in_process(residual, "res");
}

// An LSTM actor (Fig. B.1, T = 8) over DDS: its recurrent window is reset at the episode start and
// carried across ticks exactly as in-process (a freshly initialized residual actor under
// randomization; any difference in its window changes the trajectory's bits).
TEST(PolicyParticipant, LstmPolicyCarriesItsWindowAcrossTicksAsInProcess) {
  const std::filesystem::path dir = perch::test::temp_path("perch_lstm_policy_test");
  std::filesystem::create_directories(dir);
  training::TrainingConfig config;
  config.task.randomize_dynamics = true;
  config.task.residual = true;
  config.network.kind = "lstm";
  config.network.history = 8;
  config.network.hidden = 32;
  policy::PolicyDims dims;
  dims.obs_dim = training::kResidualObsDim;
  dims.hidden = 32;
  dims.window = 8;
  dims.recurrent = true;
  policy::Network<float> actor(policy::actor_spec(dims), 1);
  std::mt19937_64 rng(3);
  actor.init(rng);
  const std::filesystem::path weights = dir / "lstm.pnw";
  policy::save_weights(actor, weights);
  std::ofstream(dir / "lstm.config.toml") << training::to_toml(config);
  expect_dds_episode_equals_in_process(weights.string(), "lstm");
  std::filesystem::remove_all(dir);
}

// The test plays the twin: it publishes the goal and states, and reads the setpoints.
class FakeTwin {
 public:
  explicit FakeTwin(const std::string& ns)
      : dds_({test::test_domain_id(), "test_fake_twin"}),
        states_(dds_, set_topic(ns, kObservedStateTopic), "flight_writer"),
        goals_(dds_, set_topic(ns, kLandingGoalTopic), "latched_writer"),
        weights_(dds_, shared_topic(kPolicyWeightsTopic), "latched_writer"),
        setpoints_(dds_, set_topic(ns, kPositionSetpointTopic), "flight_reader") {}

  bool matched() const {
    return states_.matched_readers() >= 1 && weights_.matched_readers() >= 1 && setpoints_.matched_writers() >= 1;
  }
  void publish_goal(std::uint64_t episode, const training::Goal& g) {
    msg::LandingGoal_ m;
    m.episode_id(episode);
    m.p_W({g[0], g[1], g[2]});
    m.v_W({g[3], g[4], g[5]});
    m.z_axis_W({g[6], g[7], g[8]});
    m.w_B({g[9], g[10], g[11]});
    ASSERT_TRUE(goals_.write(m));
  }
  void publish_state(std::uint64_t episode, std::uint64_t step, const physics::RigidBodyState& s, std::size_t rotors,
                     double poison = 0.0) {
    DroneStateMsg m;
    m.episode_id(episode);
    m.step(step);
    m.time_s(0.002 * static_cast<double>(step));
    to_msg(s, m);
    m.rotor_speed_radps().assign(rotors, 400.0);
    if (poison != 0.0) m.p_WB_W({poison, 0.0, 1.0});
    ASSERT_TRUE(states_.write(m));
  }
  // Publishes weights and waits until the policy participant's reader acknowledged them.
  void publish_weights(const PolicyWeightsMsg& w) {
    ASSERT_TRUE(weights_.write(w));
    ASSERT_EQ(weights_.raw().wait_for_acknowledgments(eprosima::fastrtps::Duration_t(10.0)),
              eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  }
  std::optional<PositionSetpointMsg> next_setpoint(std::chrono::seconds timeout) {
    PositionSetpointMsg sp;
    if (!test::eventually([&] { return setpoints_.take(sp) == TakeResult::kSample; }, timeout)) return std::nullopt;
    return sp;
  }

 private:
  DdsParticipant dds_;
  DdsWriter<msg::DroneState_PubSubType> states_;
  DdsWriter<msg::LandingGoal_PubSubType> goals_;
  DdsWriter<msg::PolicyWeights_PubSubType> weights_;
  DdsReader<msg::PositionSetpoint_PubSubType> setpoints_;
};

TEST(PolicyParticipant, WeightsOverDdsAreCheckedAndSwappedByVersion) {
  const training::TaskConfig task = training::task_config_for_weights(kWeights);
  const std::size_t rotors = physics::load_airframe_by_name(task.airframe).rotors.size();
  const int period = training::physics_steps_per_action(task);
  policy::NetworkSpec spec;
  const policy::Vec<float> params = policy::read_weights(kWeights, spec);

  FakeTwin fake("wts");
  auto policy = test::start_perch({"policy", "--ns", "wts", "--weights", kWeights});
  ASSERT_TRUE(test::eventually([&] { return fake.matched(); }, 20s)) << policy->drain_output();
  training::LandingTask env(task, training::LandingTask::Mode::kBenchmark);
  fake.publish_goal(1, env.goal_for_angle(0.3));
  physics::RigidBodyState s;
  s.p_WB_W = {0.1, -0.05, 1.8};

  // The file's weights run as version 1.
  fake.publish_state(1, 0, s, rotors);
  auto sp = fake.next_setpoint(20s);
  ASSERT_TRUE(sp.has_value()) << policy->drain_output();
  EXPECT_EQ(sp->step(), 0u);
  EXPECT_EQ(sp->weights_version(), 1u);

  // Wrong architecture (a narrower MLP), a version that is not newer, a corrupted blob.
  policy::PolicyDims dims;
  dims.obs_dim = spec.step_input_dim - spec.goal_dim;
  dims.hidden = 16;
  dims.recurrent = false;
  dims.window = 1;
  const policy::NetworkSpec narrow = policy::actor_spec(dims);
  policy::Network<float> narrow_net(narrow, 1);
  std::mt19937_64 rng(3);
  narrow_net.init(rng);
  // One at a time: the latched weights reader keeps the newest sample only, so a sample the
  // participant has not taken yet would be replaced by the next one (acknowledged is not taken).
  std::string log;
  fake.publish_weights(to_message(narrow, narrow_net.params(), 5));
  ASSERT_TRUE(output_contains(*policy, log, "policy_weights version 5 rejected", 10s)) << log;
  fake.publish_weights(to_message(spec, params, 1));
  ASSERT_TRUE(output_contains(*policy, log, "policy_weights version 1 rejected", 10s)) << log;
  PolicyWeightsMsg corrupted = to_message(spec, params, 6);
  corrupted.blob()[200] ^= 0x40;
  fake.publish_weights(corrupted);
  ASSERT_TRUE(output_contains(*policy, log, "policy_weights version 6 rejected", 10s)) << log;
  // A NaN state: rejected, and the participant keeps answering.
  fake.publish_state(1, static_cast<std::uint64_t>(period), s, rotors, std::numeric_limits<double>::quiet_NaN());
  fake.publish_state(1, static_cast<std::uint64_t>(period), s, rotors);
  sp = fake.next_setpoint(20s);
  ASSERT_TRUE(sp.has_value()) << policy->drain_output();
  EXPECT_EQ(sp->step(), static_cast<std::uint64_t>(period));
  EXPECT_EQ(sp->weights_version(), 1u);

  // A good newer version (the same architecture, other values) is picked up at the next tick.
  policy::Vec<float> halved = params * 0.5f;
  fake.publish_weights(to_message(spec, halved, 7));
  fake.publish_state(1, 2 * static_cast<std::uint64_t>(period), s, rotors);
  sp = fake.next_setpoint(20s);
  ASSERT_TRUE(sp.has_value()) << policy->drain_output();
  EXPECT_EQ(sp->step(), 2u * static_cast<std::uint64_t>(period));
  EXPECT_EQ(sp->weights_version(), 7u);

  // A lower version after it is refused: the setpoints keep version 7.
  fake.publish_weights(to_message(spec, params, 3));
  fake.publish_state(1, 3 * static_cast<std::uint64_t>(period), s, rotors);
  sp = fake.next_setpoint(20s);
  ASSERT_TRUE(sp.has_value()) << policy->drain_output();
  EXPECT_EQ(sp->step(), 3u * static_cast<std::uint64_t>(period));
  EXPECT_EQ(sp->weights_version(), 7u);

  // Still alive: it ends on SIGTERM (exit 128 + 15), not by a crash; every reason was logged.
  ASSERT_TRUE(output_contains(*policy, log, "weights version 7 accepted", 10s)) << log;
  EXPECT_EQ(policy->terminate(), 128 + 15);
  log += policy->drain_output();
  EXPECT_NE(
      log.find("policy_weights version 5 rejected: wrong architecture: hidden [16, 16, 16], expected [128, 128, 128]"),
      std::string::npos)
      << log;
  EXPECT_NE(log.find("policy_weights version 1 rejected: version 1 is not newer than the running version 1"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("policy_weights version 6 rejected: blob of version 6: checksum mismatch"), std::string::npos)
      << log;
  EXPECT_NE(log.find("policy_weights version 3 rejected: version 3 is not newer than the running version 7"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("observed_state step " + std::to_string(period) + ": p_WB_W[0] is nan"), std::string::npos) << log;
}

TEST(PolicyParticipant, PublisherDeliversAFileAndBadInputIsNamed) {
  // `perch publish-weights` to a running policy participant: accepted as version 4.
  auto policy = test::start_perch({"policy", "--ns", "pub", "--weights", kWeights});
  auto pub = test::start_perch({"publish-weights", kWeights, "--version", "4"});
  const auto rc = pub->wait_for(30s);
  std::string pub_log = pub->drain_output();
  ASSERT_TRUE(rc.has_value()) << pub_log;
  EXPECT_EQ(*rc, 0) << pub_log;
  std::string log;
  EXPECT_TRUE(output_contains(*policy, log, "weights version 4 accepted", 10s)) << log;
  EXPECT_EQ(policy->terminate(), 128 + 15);

  // A missing weights file is named.
  auto bad = test::start_perch({"policy", "--weights", "/nonexistent/w.pnw"});
  const auto bad_rc = bad->wait_for(10s);
  const std::string bad_log = bad->drain_output();
  ASSERT_TRUE(bad_rc.has_value());
  EXPECT_NE(*bad_rc, 0);
  EXPECT_NE(bad_log.find("/nonexistent/w.pnw"), std::string::npos) << bad_log;
}

TEST(PolicyParticipant, LaunchWithPolicyFliesTheSet) {
  // `perch launch --policy`: control (policy setpoints) + policy + twin (2 readers) per set,
  // flying the in-process benchmark episode of seed 20260106 at π/8.
  const training::TaskConfig task = training::task_config_for_weights(kWeights);
  training::ActorSnapshot actor;
  actor.params = policy::read_weights(kWeights, actor.spec);
  training::LandingTask env(task, training::LandingTask::Mode::kBenchmark);
  const training::BenchmarkEpisode local = training::run_benchmark_episode(env, task, actor, M_PI / 8.0, 20260106);
  const std::string finished =
      "twin lpa: episode 1 finished after " + std::to_string(env.twin().step_index()) + " steps";
  const std::string outcome = std::string(physics::to_string(local.report.outcome)) + " (";
  auto launch = test::start_perch({"launch", "--ns", "lpa", "--seed", "20260106", "--policy", kWeights,
                                   "--twin-args=--plate-angle " + test::exact(M_PI / 8.0)});
  const auto rc = launch->wait_for(60s);
  const std::string log = launch->drain_output();
  ASSERT_TRUE(rc.has_value()) << log;
  EXPECT_EQ(*rc, 0) << log;
  EXPECT_NE(log.find("launch: process #1 lpa/policy"), std::string::npos) << log;
  EXPECT_NE(log.find("[lpa/policy]"), std::string::npos) << log;
  const std::size_t at = log.find(finished);
  ASSERT_NE(at, std::string::npos) << log;
  EXPECT_NE(log.find("): " + outcome, at), std::string::npos) << log;
  EXPECT_NE(log.find("launch: every set finished"), std::string::npos) << log;
}

}  // namespace
}  // namespace perch::twin
