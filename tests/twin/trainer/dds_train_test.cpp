// The DDS trainer (twin/trainer/dds_train.h, twin/trainer/dds_episode_source.h):
//  - DdsEpisodeSource turns a collected episode into replay rows at the policy ticks, cuts it
//    where the in-process learning rollout would stop, and rejects bad episodes with a reason;
//  - end to end: two twin sets (twin + control, separate processes, lockstep) stream episodes,
//    the trainer (in this process) ingests every step exactly once, runs the updates the data
//    allows and publishes weights whose header matches the actor and whose blob loads; episodes
//    with a gap or a NaN published beside them are rejected and counted;
//  - `perch train` is one command for both sources: an option of the other source, or an unknown
//    source, is refused naming it.
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <regex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "perch_msgs/PolicyWeightsPubSubTypes.h"
#include "physics/dynamics_params.h"
#include "physics/observation_model.h"
#include "physics/scene.h"
#include "policy/policy_inference.h"
#include "policy/weight_file.h"
#include "tests/twin/participants/participant_test_support.h"
#include "training/landing_goal.h"
#include "training/landing_task.h"
#include "training/training_config.h"
#include "twin/dds/dds_convert.h"
#include "twin/dds/dds_names.h"
#include "twin/dds/dds_waiter.h"
#include "twin/dds/policy_weights_message.h"
#include "twin/trainer/dds_episode_source.h"
#include "twin/trainer/dds_train.h"

namespace perch::twin {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;
namespace msg = perch_msgs::msg::dds_;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---------------------------------------------------------------------------------------------
// DdsEpisodeSource on hand-made episodes (no DDS).

EpisodeStepMsg make_step(std::uint64_t episode, std::uint64_t k) {
  EpisodeStepMsg s;
  s.twin_ns("twin0");
  s.episode_id(episode);
  s.step(k);
  s.time_s(0.002 * static_cast<double>(k));
  s.p_WB_W({0.0, 1e-3 * static_cast<double>(k), 2.5});  // drifting slowly, far from the plate
  s.q_WB({1.0, 0.0, 0.0, 0.0});
  s.rotor_speed_cmd_radps({400.0, 400.0, 400.0, 400.0});
  s.p_des_W({0.0, -1.0, 3.5});  // goal setpoint: a = (p − p_des)_{y,z} / s
  return s;
}

CollectedEpisode make_episode(std::uint64_t steps) {
  CollectedEpisode e;
  e.twin_ns = "twin0";
  e.episode_id = 1;
  e.started.kind(msg::EPISODE_STARTED);
  e.started.episode_id(1);
  for (const auto& n : physics::DynamicsParams::names()) e.started.mu_names().emplace_back(n);
  e.started.mu(physics::DynamicsParams{}.to_vector());
  // A goal 0.2 m above the centre of a 0.3 rad plate, along its normal (outside the forbidden sphere).
  physics::SceneParams scene;
  scene.plate_angle_rad = 0.3;
  const physics::PlateFrame plate = physics::plate_frame(scene);
  const Eigen::Vector3d p = plate.p_WP_W + 0.2 * plate.normal_W(), n = plate.normal_W();
  e.started.plate_angle_rad(0.3);
  e.started.goal_p_W({p.x(), p.y(), p.z()});
  e.started.goal_v_W({0.0, 0.0, 0.0});
  e.started.goal_z_axis_W({n.x(), n.y(), n.z()});
  e.started.goal_w_B({0.0, 0.0, 0.0});
  e.finished.kind(msg::EPISODE_FINISHED);
  e.finished.step_count(steps);
  e.finished.outcome("timeout");
  for (std::uint64_t k = 0; k < steps; ++k) e.steps.push_back(make_step(1, k));
  return e;
}

training::TaskConfig task_config() {
  training::TaskConfig t;  // 50 Hz policy on 2 ms physics steps: N = 10
  t.action_scale_m = 2.0;
  return t;
}

TEST(DdsEpisodeSource, RowsAtPolicyTicksWithFeaturesActionsAndGoal) {
  const DdsEpisodeSource source(task_config());
  ASSERT_EQ(source.period_steps(), 10);
  const CollectedEpisode in = make_episode(95);  // ticks at 0, 10, …, 90: 9 full transitions
  SourcedEpisode out;
  ASSERT_EQ(source.convert(in, out), "");
  const training::Episode& ep = out.episode;
  ASSERT_EQ(ep.length(), 9);
  EXPECT_EQ(out.steps_used, 91u);
  EXPECT_EQ(ep.end, training::EpisodeEnd::kTruncated);
  EXPECT_FALSE(out.goal_reached);
  ASSERT_EQ(ep.features.rows(), training::LandingFeatures::kDim);
  ASSERT_EQ(ep.features.cols(), 10);
  for (int t = 0; t <= 9; ++t) {
    // p of step t·N, quaternion w first.
    EXPECT_DOUBLE_EQ(ep.features(1, t), 1e-3 * 10 * t);
    EXPECT_DOUBLE_EQ(ep.features(6, t), 1.0);
    EXPECT_DOUBLE_EQ(ep.achieved_goal(2, t), 2.5);
    EXPECT_DOUBLE_EQ(ep.features(training::LandingFeatures::kTime, t), t / 50.0);
  }
  // Action from the goal setpoint: y: (p_y + 1) / 2, z: (2.5 − 3.5) / 2 = −0.5; a_{t−1} in features.
  EXPECT_NEAR(ep.action(0, 0), 0.5, 1e-12);
  EXPECT_NEAR(ep.action(1, 0), -0.5, 1e-12);
  EXPECT_NEAR(ep.action(0, 3), (0.03 + 1.0) / 2.0, 1e-12);
  EXPECT_DOUBLE_EQ(ep.features(13, 0), 0.0);
  EXPECT_DOUBLE_EQ(ep.features(13, 4), ep.action(0, 3));
  EXPECT_DOUBLE_EQ(ep.goal[1], in.started.goal_p_W()[1]);
  EXPECT_DOUBLE_EQ(ep.goal[8], in.started.goal_z_axis_W()[2]);
  EXPECT_EQ(ep.privileged.size(), static_cast<Eigen::Index>(physics::DynamicsParams::names().size()));
  EXPECT_DOUBLE_EQ(ep.context[0], 0.3);
}

// What the policy saw is rebuilt from the streamed truth with the twin's observation channel: a
// latency of one policy period shows every tick the state of the tick before; nominal μ records
// no second copy. A residual task is refused (its streamed actions are the total ones).
TEST(DdsEpisodeSource, ObservedFeaturesAreTheTruthThroughTheChannelOfMu) {
  const DdsEpisodeSource source(task_config());
  CollectedEpisode in = make_episode(95);
  physics::DynamicsParams mu;
  mu.latency_steps = 10;
  in.started.mu(mu.to_vector());
  in.started.seed(77);
  SourcedEpisode out;
  ASSERT_EQ(source.convert(in, out), "");
  const training::Episode& ep = out.episode;
  ASSERT_EQ(ep.observed_features.cols(), ep.features.cols());
  EXPECT_EQ(ep.observed_features.col(0), ep.features.col(0));
  for (int t = 1; t < ep.features.cols(); ++t) {
    EXPECT_DOUBLE_EQ(ep.observed_features(1, t), ep.features(1, t - 1)) << "tick " << t;
    EXPECT_EQ(ep.observed_features.col(t).tail<3>(), ep.features.col(t).tail<3>()) << "tick " << t;
  }
  SourcedEpisode nominal;
  ASSERT_EQ(source.convert(make_episode(95), nominal), "");
  EXPECT_EQ(nominal.episode.observed_features.size(), 0);
  training::TaskConfig residual = task_config();
  residual.residual = true;
  EXPECT_THROW(DdsEpisodeSource{residual}, std::invalid_argument);
}

// The observation noise is rebuilt with the seed STARTED names (a task episode's is
// training::observation_seed, not the episode seed's): the same draws as the twin's channel.
TEST(DdsEpisodeSource, ObservationNoiseIsRebuiltWithTheSeedTheTwinUsed) {
  const DdsEpisodeSource source(task_config());
  CollectedEpisode in = make_episode(95);
  physics::DynamicsParams mu;
  mu.position_noise_std_m = 0.01;
  in.started.mu(mu.to_vector());
  in.started.seed(77);
  in.started.observation_seed(123456789);
  SourcedEpisode out;
  ASSERT_EQ(source.convert(in, out), "");
  physics::ObservationChannel channel;  // the twin's, from the seed it announced
  channel.reset(mu, body_state(in.steps[0]), 123456789);
  std::vector<physics::RigidBodyState> seen{body_state(in.steps[0])};
  for (std::size_t k = 1; k < in.steps.size(); ++k) {
    channel.push(body_state(in.steps[k]));
    seen.push_back(channel.observed(body_state(in.steps[k])));
  }
  const training::Episode& ep = out.episode;
  ASSERT_EQ(ep.observed_features.cols(), ep.features.cols());
  for (int t = 1; t < ep.features.cols(); ++t) {
    EXPECT_EQ(ep.observed_features(1, t), seen[static_cast<std::size_t>(t) * 10].p_WB_W.y()) << "tick " << t;
    EXPECT_NE(ep.observed_features(1, t), ep.features(1, t)) << "tick " << t << ": no noise";
  }
}

TEST(DdsEpisodeSource, PolicyActionsAreTakenAsSent) {
  CollectedEpisode in = make_episode(31);
  for (auto& s : in.steps) {
    s.has_action(true);
    s.action({0.25, -0.75});
  }
  SourcedEpisode out;
  ASSERT_EQ(DdsEpisodeSource(task_config()).convert(in, out), "");
  ASSERT_EQ(out.episode.length(), 3);
  EXPECT_DOUBLE_EQ(out.episode.action(0, 2), 0.25);
  EXPECT_DOUBLE_EQ(out.episode.action(1, 2), -0.75);
}

TEST(DdsEpisodeSource, ContactMidTickEndsTerminalAtThatState) {
  CollectedEpisode in = make_episode(100);
  for (std::size_t k = 25; k < in.steps.size(); ++k) in.steps[k].in_contact(true);
  SourcedEpisode out;
  ASSERT_EQ(DdsEpisodeSource(task_config()).convert(in, out), "");
  // Ticks 0 → 10, 10 → 20, then 20 → the contact at 25 (LandingTask::step stops there).
  ASSERT_EQ(out.episode.length(), 3);
  EXPECT_EQ(out.episode.end, training::EpisodeEnd::kTerminal);
  EXPECT_EQ(out.steps_used, 26u);
  EXPECT_DOUBLE_EQ(out.episode.features(1, 3), 1e-3 * 25);
}

// The twin's stream ends at its judge: a crash ends the twin's episode at the first contact, and
// that state (the one after the last streamed step) is not streamed; the FINISHED outcome says
// what ended it. As in process, the episode ends terminal there (its last state the last one
// streamed); until 2026-12-25 the partial tick was cut and the episode truncated and
// bootstrapped, so a DDS-fed learner never saw a crash (found by the in-process-vs-DDS run of
// docs/dds.md: a 6 % training goal rate over DDS against 43 % in process).
TEST(DdsEpisodeSource, AStreamThatTheJudgeEndedByAContactEndsTerminal) {
  CollectedEpisode in = make_episode(26);  // steps 0..25 streamed, the crash at 26 not
  in.finished.outcome("crashed");
  SourcedEpisode out;
  ASSERT_EQ(DdsEpisodeSource(task_config()).convert(in, out), "");
  ASSERT_EQ(out.episode.length(), 3);  // 0 → 10, 10 → 20, 20 → 25 (the last streamed)
  EXPECT_EQ(out.episode.end, training::EpisodeEnd::kTerminal);
  EXPECT_EQ(out.steps_used, 26u);
  // A contact streamed in the last, partial tick ends it there too.
  in = make_episode(26);
  in.steps[23].in_contact(true);
  ASSERT_EQ(DdsEpisodeSource(task_config()).convert(in, out), "");
  ASSERT_EQ(out.episode.length(), 3);
  EXPECT_EQ(out.episode.end, training::EpisodeEnd::kTerminal);
  EXPECT_EQ(out.steps_used, 24u);
  // Ended at a tick's state (steps 0..20): the last transition, 10 → 20, is the terminal one.
  in = make_episode(21);
  in.finished.outcome("out_of_bounds");
  ASSERT_EQ(DdsEpisodeSource(task_config()).convert(in, out), "");
  ASSERT_EQ(out.episode.length(), 2);
  EXPECT_EQ(out.episode.end, training::EpisodeEnd::kTerminal);
  // Ended by the time limit, or by the twin itself (no verdict of the judge): the partial tick is
  // no transition, and the episode is truncated.
  for (const char* twin_end : {"timeout", "aborted", "diverged", "rejected_command"}) {
    in = make_episode(26);
    in.finished.outcome(twin_end);
    ASSERT_EQ(DdsEpisodeSource(task_config()).convert(in, out), "") << twin_end;
    EXPECT_EQ(out.episode.length(), 2) << twin_end;
    EXPECT_EQ(out.episode.end, training::EpisodeEnd::kTruncated) << twin_end;
    EXPECT_EQ(out.steps_used, 21u) << twin_end;
  }
}

TEST(DdsEpisodeSource, ReachingTheGoalStopsTheEpisode) {
  CollectedEpisode in = make_episode(60);
  // At rest on the goal, z_B along the plate normal, from step 20 on.
  physics::SceneParams scene;
  scene.plate_angle_rad = 0.3;
  const Eigen::Quaterniond q(physics::plate_frame(scene).R_WP);
  for (std::size_t k = 20; k < in.steps.size(); ++k) {
    in.steps[k].p_WB_W(in.started.goal_p_W());
    in.steps[k].q_WB({q.w(), q.x(), q.y(), q.z()});
  }
  SourcedEpisode out;
  ASSERT_EQ(DdsEpisodeSource(task_config()).convert(in, out), "");
  EXPECT_TRUE(out.goal_reached);
  EXPECT_EQ(out.episode.length(), 2);
  EXPECT_EQ(out.episode.end, training::EpisodeEnd::kTruncated);  // as run_episode leaves it
}

// The tolerance curriculum (TaskConfig::tolerance_scale_final) as the in-process LandingTask
// applies it: a state 0.75 × the position tolerance off the goal is the goal at scale 1, not at
// the trainer's later scale 0.5.
TEST(DdsEpisodeSource, TheGoalIsJudgedAtTheCurriculumsTolerance) {
  CollectedEpisode in = make_episode(60);
  physics::SceneParams scene;
  scene.plate_angle_rad = 0.3;
  const Eigen::Quaterniond q(physics::plate_frame(scene).R_WP);
  const training::TaskConfig task = task_config();
  const double off = 0.75 * task.tolerance.position_m;
  for (std::size_t k = 20; k < in.steps.size(); ++k) {
    in.steps[k].p_WB_W({in.started.goal_p_W()[0] + off, in.started.goal_p_W()[1], in.started.goal_p_W()[2]});
    in.steps[k].q_WB({q.w(), q.x(), q.y(), q.z()});
  }
  const DdsEpisodeSource source(task);
  SourcedEpisode loose, tight;
  ASSERT_EQ(source.convert(in, loose, 1.0), "");
  ASSERT_EQ(source.convert(in, tight, 0.5), "");
  EXPECT_TRUE(loose.goal_reached);
  EXPECT_EQ(loose.episode.length(), 2);
  EXPECT_FALSE(tight.goal_reached);
  EXPECT_GT(tight.episode.length(), 2);
}

TEST(DdsEpisodeSource, BadEpisodesAreRejectedWithAReason) {
  const DdsEpisodeSource source(task_config());
  SourcedEpisode out;
  const auto reason = [&](const CollectedEpisode& e) { return source.convert(e, out); };

  CollectedEpisode gap = make_episode(40);
  gap.steps.erase(gap.steps.begin() + 12);
  gap.finished.step_count(39);
  EXPECT_NE(reason(gap).find("step 12 is numbered 13 (a gap"), std::string::npos) << reason(gap);

  CollectedEpisode nan = make_episode(40);
  nan.steps[7].v_WB_W({0.0, kNaN, 0.0});
  EXPECT_NE(reason(nan).find("step 7: v_WB_W[1] is nan"), std::string::npos) << reason(nan);

  CollectedEpisode count = make_episode(40);
  count.finished.step_count(41);
  EXPECT_NE(reason(count).find("40 steps, FINISHED announced 41"), std::string::npos) << reason(count);

  CollectedEpisode mu = make_episode(40);
  mu.started.mu({1.0});
  EXPECT_NE(reason(mu).find("μ has 1 values"), std::string::npos) << reason(mu);

  CollectedEpisode goal = make_episode(40);
  goal.started.goal_p_W({kNaN, kNaN, kNaN});
  EXPECT_NE(reason(goal).find("no goal"), std::string::npos) << reason(goal);

  CollectedEpisode action = make_episode(40);
  action.steps[3].has_action(true);
  action.steps[3].action({1.5, 0.0});
  EXPECT_NE(reason(action).find("action 1.5"), std::string::npos) << reason(action);

  // A benchmark episode (the twin's perch commit armed) would put its motor cut into the rows.
  CollectedEpisode committed = make_episode(40);
  committed.started.perch_commit(true);
  EXPECT_NE(reason(committed).find("perch commit armed"), std::string::npos) << reason(committed);
  EXPECT_NE(reason(committed).find("--learning-episodes"), std::string::npos) << reason(committed);

  CollectedEpisode shortie = make_episode(10);
  EXPECT_NE(reason(shortie).find("too short: 10 steps"), std::string::npos) << reason(shortie);

  EXPECT_EQ(reason(make_episode(40)), "");
}

// ---------------------------------------------------------------------------------------------
// End to end over DDS.

// A small, fast config: 32-wide MLP, no demonstrations, one update per policy step.
// The shipped default config (its task as the learning runs have it), made small and fast.
training::TrainingConfig small_config() {
  training::TrainingConfig c =
      training::load_training_config(std::string(PERCH_SOURCE_DIR) + "/training/configs/default.toml");
  c.seed = 5;
  c.demos.episodes = 0;
  c.task.demonstrator = "hover";  // no demonstrations are flown here; the DDS data is what matters
  c.network.hidden = 32;
  c.td3.batch_size = 32;
  c.schedule.updates = 100000;
  c.schedule.env_steps_per_update = 1.0;
  c.schedule.warmup_env_steps = 0;
  return c;
}

// Steps of each finished episode in a twin's log ("episode N finished after S steps").
std::vector<std::uint64_t> finished_steps(const std::string& log) {
  std::vector<std::uint64_t> out;
  const std::regex re("episode [0-9]+ finished after ([0-9]+) steps");
  for (auto it = std::sregex_iterator(log.begin(), log.end(), re); it != std::sregex_iterator(); ++it) {
    out.push_back(std::stoull((*it)[1].str()));
  }
  return out;
}

// The DDS trainer on a thread of the test: its report, exit code and error once `done`; on
// destruction (a failed assertion) it is asked to stop and joined.
struct TrainerThread {
  TrainerThread(const DdsTrainOptions& o, ShutdownSignal& shutdown) : shutdown(shutdown) {
    thread = std::thread([this, o] {
      try {
        rc = run_dds_trainer(o, this->shutdown, &report);
      } catch (const std::exception& e) {
        error = e.what();
      }
      done = true;
    });
  }
  ~TrainerThread() {
    if (thread.joinable()) {
      shutdown.request();
      thread.join();
    }
  }
  void join() { thread.join(); }
  ShutdownSignal& shutdown;
  DdsTrainReport report;
  int rc = -1;
  std::string error;
  std::atomic<bool> done{false};
  std::thread thread;
};

TEST(DdsTrain, TwoTwinSetsEveryStepOnceUpdatesAndWeights) {
  ShutdownSignal shutdown;  // first, so that every DDS thread inherits the blocked signals
  const fs::path out = fs::path(testing::TempDir()) / ("dds_train_" + std::to_string(test::test_domain_id()));
  fs::remove_all(out);

  DdsTrainOptions o;
  o.domain_id = test::test_domain_id();
  o.ns_allow = {"twin0", "twin1"};
  o.config = small_config();
  o.publish_every_updates = 10;
  o.max_episodes = 4;     // 2 per set
  o.idle_timeout_s = 40;  // a bound if a set never delivers (the test then fails on the counts)
  o.out = out;
  o.quiet = true;

  // A policy's view of the weights topic, and a bad "set" beside the real ones.
  DdsParticipant observer({test::test_domain_id(), "test_observer"});
  DdsReader<msg::PolicyWeights_PubSubType> weights(observer, shared_topic(kPolicyWeightsTopic), "latched_reader");
  EpisodeStreamWriter bad(observer, "twin1");

  TrainerThread trainer(o, shutdown);

  // Bad episodes first: a gap (episode 1000) and a NaN state (1001), caught by the collector, and
  // one without a goal (1002), caught by the episode source.
  ASSERT_TRUE(test::eventually([&] { return bad.matched_trainers() == 1 || trainer.done.load(); }, 20s));
  ASSERT_FALSE(trainer.done.load()) << "the trainer ended early: " << trainer.error;
  const auto publish = [&](std::uint64_t id, int steps, bool goal, int skip, int nan_at) {
    msg::LandingGoal_ g;
    g.p_W({0.0, -2.0, 1.2});
    g.z_axis_W({0.0, 0.0, 1.0});
    ASSERT_TRUE(bad.publish_start(id, 1, physics::DynamicsParams::names(), physics::DynamicsParams{}.to_vector(),
                                  goal ? &g : nullptr));
    for (int k = 0; k < steps; ++k) {
      if (k == skip) continue;
      EpisodeStepMsg s = make_step(id, static_cast<std::uint64_t>(k));
      if (k == nan_at) s.p_WB_W({kNaN, 0.0, 2.5});
      ASSERT_TRUE(bad.publish_step(s));
    }
    EpisodeEventMsg e;
    e.episode_id(id);
    e.step_count(static_cast<std::uint64_t>(steps));
    e.outcome("timeout");
    ASSERT_TRUE(bad.publish_end(e));
  };
  publish(1000, 40, true, 12, -1);
  publish(1001, 40, true, -1, 20);
  publish(1002, 40, false, -1, -1);
  ASSERT_TRUE(bad.wait_delivered(5000ms));

  // Two twin sets, each twin + control (goal setpoints) in its own process, lockstep.
  std::vector<std::unique_ptr<ChildProcess>> controls, twins;
  for (const std::string ns : {"twin0", "twin1"}) {
    controls.push_back(test::start_perch({"control", "--ns", ns, "--goal-offset", "0,0,1"}));
    twins.push_back(test::start_perch({"twin", "--ns", ns, "--episodes", "2", "--seed", ns == "twin0" ? "11" : "21",
                                       "--time-limit", "0.5", "--expect-trainers", "1"}));
  }
  std::map<std::string, std::uint64_t> twin_steps;
  std::uint64_t expected_transitions = 0;
  for (std::size_t i = 0; i < twins.size(); ++i) {
    const auto code = twins[i]->wait_for(30s);
    const std::string log = twins[i]->drain_output();
    ASSERT_EQ(code, std::optional<int>(0)) << log;
    const auto steps = finished_steps(log);
    ASSERT_EQ(steps.size(), 2u) << log;
    for (std::uint64_t n : steps) {
      twin_steps[i == 0 ? "twin0" : "twin1"] += n;
      expected_transitions += (n - 1) / 10;  // full policy ticks; nothing ends these 0.5 s flights early
    }
  }
  trainer.join();
  ASSERT_EQ(trainer.error, "");
  ASSERT_EQ(trainer.rc, 0);

  // Every step of every real episode exactly once, per set.
  EXPECT_EQ(trainer.report.episodes_accepted, 4u);
  EXPECT_EQ(trainer.report.episodes_by_ns["twin0"], 2u);
  EXPECT_EQ(trainer.report.episodes_by_ns["twin1"], 2u);
  EXPECT_EQ(trainer.report.steps_by_ns["twin0"], twin_steps["twin0"]);
  // twin1's count also holds the bad episode 1002 (collected, then rejected by the source).
  EXPECT_EQ(trainer.report.steps_by_ns["twin1"], twin_steps["twin1"] + 40);
  EXPECT_EQ(trainer.report.collector.duplicate_steps, 0u);
  // The bad ones: the gap (steps 0..11 taken, step 12 missing, episode dropped), the NaN (step 20
  // malformed, so a gap at step 21, episode dropped), no goal (collected, rejected by the source).
  EXPECT_EQ(trainer.report.collector.steps_accepted, twin_steps["twin0"] + twin_steps["twin1"] + 12 + 20 + 40);
  EXPECT_EQ(trainer.report.collector.missing_steps, 2u);
  EXPECT_EQ(trainer.report.collector.malformed, 1u);
  EXPECT_EQ(trainer.report.collector.incomplete_episodes, 2u);
  EXPECT_EQ(trainer.report.episodes_rejected, 1u);

  // Updates: one per transition (env_steps_per_update = 1, no warm-up).
  EXPECT_EQ(trainer.report.transitions, static_cast<std::int64_t>(expected_transitions));
  EXPECT_EQ(trainer.report.updates, trainer.report.transitions);
  EXPECT_GE(trainer.report.weights_published, 2u);

  // The newest weights message: its header describes the actor and its blob loads.
  PolicyWeightsMsg w;
  ASSERT_TRUE(test::eventually(
      [&] {
        PolicyWeightsMsg s;
        bool got = false;
        while (weights.take(s) == TakeResult::kSample) {
          w = s;
          got = true;
        }
        return got && w.version() == trainer.report.last_version;
      },
      5s))
      << "newest version seen " << w.version() << ", trainer's last " << trainer.report.last_version;
  EXPECT_EQ(w.architecture(), "mlp");
  EXPECT_EQ(w.obs_dim(), static_cast<std::uint32_t>(training::GoalLayout::kDim + training::kLandingObsDim));
  EXPECT_EQ(w.act_dim(), 2u);
  EXPECT_EQ(w.hidden(), (std::vector<std::uint32_t>{32, 32, 32}));
  policy::NetworkSpec file_spec;
  // The run directory of `perch train`: its config, a metrics row per publication, final/ weights.
  EXPECT_TRUE(fs::exists(out / "config.toml"));
  EXPECT_TRUE(fs::exists(out / "checkpoints" / "latest"));
  // Checkpoints on the schedule (every schedule.checkpoint_every_updates) and at the end, not one per
  // publication: this short run publishes several times and keeps one checkpoint, its last state.
  ASSERT_LT(trainer.report.updates, o.config.schedule.checkpoint_every_updates);
  EXPECT_GT(trainer.report.weights_published, 1u);
  int checkpoints = 0;
  for (const fs::directory_entry& e : fs::directory_iterator(out / "checkpoints")) checkpoints += e.is_directory();
  EXPECT_EQ(checkpoints, 1);
  EXPECT_TRUE(fs::is_directory(out / "checkpoints" / ("u" + std::to_string(trainer.report.updates))));
  std::ifstream metrics(out / "metrics.csv");
  std::string header, row;
  ASSERT_TRUE(std::getline(metrics, header));
  EXPECT_EQ(header.rfind("q_updates,", 0), 0u) << header;
  EXPECT_TRUE(std::getline(metrics, row)) << "no metrics row";
  const policy::Vec<float> file_params = policy::read_weights(out / "final" / "actor.pnw", file_spec);
  EXPECT_EQ(check_header(w, file_spec), "");
  const DecodedWeights decoded = from_message(w);
  EXPECT_TRUE(decoded.spec == file_spec);
  ASSERT_EQ(decoded.params.size(), file_params.size());
  policy::PolicyInference actor(decoded.spec, decoded.params);
  auto state = actor.make_state();
  std::vector<float> g(static_cast<std::size_t>(actor.goal_dim()), 0.1f),
      s(static_cast<std::size_t>(actor.obs_dim()), 0.2f), a(2, kNaN);
  ASSERT_EQ(actor.act(g.data(), s.data(), state, a.data()), policy::InferenceStatus::kOk);
  EXPECT_TRUE(std::isfinite(a[0]) && std::isfinite(a[1]));
  EXPECT_TRUE(a[0] >= -1.0f && a[0] <= 1.0f);
  fs::remove_all(out);
}

// Given a trainer whose whole budget is smaller than one episode's updates, and a set that would
// fly six episodes but waits for the trainer's demand (perch twin --await-demand), when the
// trainer has spent its budget (it then asks for no more data), then the set flies no further
// episode: at most the one it started while the trainer took in the first (a set runs at most one
// episode ahead of the demand), and it waits, saying so at its end.
// A quiet trainer of small_config() for the one set `ns`, `updates` in all.
DdsTrainOptions one_set_trainer(const std::string& ns, std::int64_t updates, std::int64_t publish_every) {
  DdsTrainOptions o;
  o.domain_id = test::test_domain_id();
  o.ns_allow = {ns};
  o.config = small_config();
  o.config.schedule.updates = updates;
  o.publish_every_updates = publish_every;
  o.idle_timeout_s = 40;
  o.quiet = true;
  return o;
}

TEST(DdsTrain, ThrottledSetsFlyNoFasterThanTheTrainerLearns) {
  ShutdownSignal shutdown;
  // One 0.5 s episode gives 24 transitions, so 24 updates: more than the budget.
  TrainerThread trainer(one_set_trainer("thr", 10, 5), shutdown);

  auto control = test::start_perch({"control", "--ns", "thr", "--goal-offset", "0,0,1"});
  auto twin = test::start_perch(
      {"twin", "--ns", "thr", "--episodes", "6", "--seed", "31", "--time-limit", "0.5", "--await-demand"});
  ASSERT_TRUE(test::eventually([&] { return trainer.done.load(); }, 40s)) << "the trainer did not end";
  trainer.join();
  ASSERT_EQ(trainer.error, "");
  ASSERT_EQ(trainer.rc, 0);
  EXPECT_EQ(trainer.report.updates, 10);
  EXPECT_GE(trainer.report.episodes_accepted, 1u);
  EXPECT_GE(trainer.report.data_requests, 1u);
  std::this_thread::sleep_for(3s);  // time for several more 0.5 s episodes, were the set not waiting
  EXPECT_FALSE(twin->poll().has_value()) << "the set ended instead of waiting for the trainer";
  twin->terminate();
  control->terminate();
  const std::string log = twin->drain_output();
  const auto steps = finished_steps(log);
  EXPECT_GE(steps.size(), 1u) << log;
  EXPECT_LE(steps.size(), 2u) << log;
  EXPECT_NE(log.find("for the trainer's demand"), std::string::npos) << log;
}

// The actor goes out whenever the trainer starts asking for data after updating, whatever
// --publish-every says: the episodes it asks for fly the actor of their start, as in-process.
TEST(DdsTrain, WeightsGoOutWheneverTheTrainerAsksForData) {
  ShutdownSignal shutdown;
  DdsTrainOptions o = one_set_trainer("wod", 1200, /*publish_every=*/100000);  // never by the count
  // 0.5 s episodes of 24 transitions allow 240 updates each: the budget needs 5 of them. A set
  // flies on until the trainer's "enough" reaches it, which it can do only after receiving the
  // episode, so one request can bring 2 episodes (3 on a slow build such as TSan's), never 5: the
  // trainer runs out of data, asks, learns; at least twice in 1200 updates.
  o.config.schedule.env_steps_per_update = 0.1;
  TrainerThread trainer(o, shutdown);
  auto control = test::start_perch({"control", "--ns", "wod", "--goal-offset", "0,0,1"});
  auto twin = test::start_perch(
      {"twin", "--ns", "wod", "--episodes", "10", "--seed", "41", "--time-limit", "0.5", "--await-demand"});
  ASSERT_TRUE(test::eventually([&] { return trainer.done.load(); }, 40s)) << "the trainer did not end";
  trainer.join();
  twin->terminate();
  control->terminate();
  ASSERT_EQ(trainer.error, "");
  ASSERT_EQ(trainer.rc, 0);
  EXPECT_EQ(trainer.report.updates, 1200);
  EXPECT_GE(trainer.report.data_requests, 2u);
  // One publication at each request after the first (at 0 updates the sets fly their own file),
  // and the last one at the end of the budget.
  EXPECT_EQ(trainer.report.weights_published, trainer.report.data_requests);
  EXPECT_EQ(trainer.report.last_version_updates, 1200);
}

// Runs `perch <args...>` to its end; returns the exit code and the merged output.
std::pair<int, std::string> run_perch(std::vector<std::string> args) {
  args.insert(args.begin(), test::perch_binary());
  ChildProcess p(std::move(args));
  const auto rc = p.wait_for(30s);
  return {rc.value_or(-1), p.drain_output()};
}

TEST(TrainCommand, OneCommandForBothSources) {
  const auto [rc, out] = run_perch({"train", "--help"});
  EXPECT_EQ(rc, 0) << out;
  for (const char* option : {"--source", "--resume", "--threads", "--ns-allow", "--publish-every", "--idle-timeout"}) {
    EXPECT_NE(out.find(option), std::string::npos) << option << " missing from\n" << out;
  }
}

TEST(TrainCommand, OptionsOfTheOtherSourceAreRefusedNamingThem) {
  const auto [rc, out] = run_perch({"train", "--source", "dds", "--threads", "2", "--updates", "1"});
  EXPECT_NE(rc, 0) << out;
  EXPECT_NE(out.find("--threads does not apply with --source dds"), std::string::npos) << out;
  const auto [rc_local, out_local] = run_perch({"train", "--ns-allow", "twin0", "--updates", "1"});
  EXPECT_NE(rc_local, 0) << out_local;
  EXPECT_NE(out_local.find("--ns-allow does not apply with --source local"), std::string::npos) << out_local;
}

TEST(TrainCommand, UnknownSourceIsRefusedNamingIt) {
  const auto [rc, out] = run_perch({"train", "--source", "x", "--updates", "1"});
  EXPECT_NE(rc, 0) << out;
  EXPECT_NE(out.find("--source: x not in {local,dds}"), std::string::npos) << out;
}

// --resume across sources is refused naming the run, and so is a DDS run with nothing to resume
// (before, it silently started afresh and published untrained weights under a newer version).
TEST(TrainCommand, ResumingTheWrongKindOfRunIsRefusedNamingIt) {
  const fs::path root = fs::path(testing::TempDir()) / ("resume_kinds_" + std::to_string(test::test_domain_id()));
  fs::remove_all(root);
  const std::string config = std::string(PERCH_SOURCE_DIR) + "/tests/cluster/cluster_train.toml";
  const auto [rc, out] = run_perch({"train", "--config", config, "--updates", "0", "--out", (root / "local").string()});
  ASSERT_EQ(rc, 0) << out;
  const auto [rc1, out1] = run_perch({"train", "--source", "dds", "--resume", (root / "local").string()});
  EXPECT_NE(rc1, 0) << out1;
  EXPECT_NE(out1.find("is not a run of the DDS trainer"), std::string::npos) << out1;
  // A DDS run directory as the DDS trainer starts it: config and metrics header, no checkpoint.
  fs::create_directories(root / "dds" / "checkpoints");
  fs::copy_file(root / "local" / "config.toml", root / "dds" / "config.toml");
  std::ofstream(root / "dds" / "metrics.csv")
      << "q_updates,env_steps,episodes,wall_s,critic_loss,q_mean,weights_version\n";
  const auto [rc2, out2] = run_perch({"train", "--source", "dds", "--resume", (root / "dds").string()});
  EXPECT_NE(rc2, 0) << out2;
  EXPECT_NE(out2.find("has no checkpoint yet"), std::string::npos) << out2;
  const auto [rc3, out3] = run_perch({"train", "--resume", (root / "dds").string()});
  EXPECT_NE(rc3, 0) << out3;
  EXPECT_NE(out3.find("is a run of the DDS trainer: resume it with --source dds"), std::string::npos) << out3;
  fs::remove_all(root);
}

}  // namespace
}  // namespace perch::twin
