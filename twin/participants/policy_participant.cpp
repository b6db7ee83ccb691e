#include "twin/participants/policy_participant.h"

#include <chrono>
#include <cmath>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "control/perching_demonstrator.h"
#include "control/policy_action.h"
#include "perch_msgs/DroneStatePubSubTypes.h"
#include "perch_msgs/LandingGoalPubSubTypes.h"
#include "perch_msgs/PolicyWeightsPubSubTypes.h"
#include "perch_msgs/PositionSetpointPubSubTypes.h"
#include "physics/airframe.h"
#include "policy/weight_file.h"
#include "training/landing_benchmark.h"
#include "training/landing_goal.h"
#include "training/landing_rules.h"
#include "training/rollout.h"
#include "twin/dds/dds_convert.h"
#include "twin/dds/dds_endpoint.h"
#include "twin/dds/dds_names.h"
#include "twin/dds/dds_waiter.h"
#include "twin/dds/policy_weights_message.h"
#include "twin/participants/state_answering.h"
#include "twin/participants/trainer_demand_reader.h"

namespace perch::twin {

namespace msg = perch_msgs::msg::dds_;
using Clock = std::chrono::steady_clock;

void PolicyParticipantOptions::validate() const {
  const auto bad = [](const std::string& what) { throw std::invalid_argument("policy: " + what); };
  validate_namespace(ns);
  validate_domain_id(domain_id);
  if (weights.empty()) bad("--weights is required");
  if (!std::filesystem::is_regular_file(weights)) bad("weights file '" + weights + "' does not exist");
  if (!task_config.empty() && !std::filesystem::is_regular_file(task_config))
    bad("task config '" + task_config + "' does not exist");
  if (!(wait_timeout_s > 0)) bad("wait timeout must be > 0 s, got " + std::to_string(wait_timeout_s));
  if (!(exploration.action_noise >= 0))
    bad("action noise must be >= 0, got " + std::to_string(exploration.action_noise));
  if (!(exploration.parameter_noise_sigma >= 0)) {
    bad("parameter noise must be >= 0, got " + std::to_string(exploration.parameter_noise_sigma));
  }
}

void WeightsPublishOptions::validate() const {
  const auto bad = [](const std::string& what) { throw std::invalid_argument("publish-weights: " + what); };
  validate_domain_id(domain_id);
  if (!std::filesystem::is_regular_file(weights)) bad("weights file '" + weights + "' does not exist");
  if (version < 1) bad("version must be >= 1, got " + std::to_string(version));
  if (expected_readers < 0) bad("expected readers must be >= 0, got " + std::to_string(expected_readers));
  if (!(timeout_s > 0)) bad("timeout must be > 0 s, got " + std::to_string(timeout_s));
}

namespace {

class PolicyRunner {
 public:
  PolicyRunner(const PolicyParticipantOptions& o, ShutdownSignal& shutdown)
      : o_(o),
        shutdown_(shutdown),
        task_config_(training::task_config_for_weights(o.weights, o.task_config)),
        rotor_count_(physics::load_airframe_by_name(task_config_.airframe).rotors.size()),
        dds_(disabled_until_enable({o.domain_id, "perch_policy_" + o.ns, "policy"})),
        // What the policy sees: the twin's observation channel, or the real drone's estimate.
        states_(dds_, set_topic(o.ns, kObservedStateTopic), "flight_reader"),
        goals_(dds_, set_topic(o.ns, kLandingGoalTopic), "latched_reader"),
        weights_(dds_, shared_topic(kPolicyWeightsTopic), "latched_reader"),
        setpoints_(dds_, set_topic(o.ns, kPositionSetpointTopic), "flight_writer"),
        reject_log_("policy " + o.ns),
        base_(
            training::task_perching_demonstrator(task_config_, physics::load_airframe_by_name(task_config_.airframe))) {
    actor_.params = policy::read_weights(o.weights, actor_.spec);
    // The actor must take the task's goal and observation and give its action (training/td3.h).
    const int goal_dim = training::GoalLayout::kDim, obs_dim = training::landing_obs_dim(task_config_), action_dim = 2;
    if (actor_.spec.goal_dim != goal_dim || actor_.spec.step_input_dim - actor_.spec.goal_dim != obs_dim ||
        actor_.spec.output_dim != action_dim || actor_.spec.late_input_dim != 0) {
      throw std::runtime_error("policy: " + o.weights + " is not an actor of this landing task: goal " +
                               std::to_string(actor_.spec.goal_dim) + " + observation " +
                               std::to_string(actor_.spec.step_input_dim - actor_.spec.goal_dim) + " inputs → " +
                               std::to_string(actor_.spec.output_dim) + " actions (late input " +
                               std::to_string(actor_.spec.late_input_dim) + "), the task needs " +
                               std::to_string(goal_dim) + " + " + std::to_string(obs_dim) + " → " +
                               std::to_string(action_dim) + " (late input 0)");
    }
    rng_.seed(o.exploration_seed);
    episode_noise_ = o_.exploration;
    runner_ = std::make_unique<training::ActorRunner>(actor_, episode_noise_, rng_);
    version_ = o.weights_version;
    period_steps_ = static_cast<std::uint64_t>(training::physics_steps_per_action(task_config_));
    action_params_ = training::task_action_params(task_config_);
    obs_.resize(training::landing_obs_dim(task_config_));
    waiter_.attach(states_.data_condition());
    waiter_.attach(goals_.data_condition());
    waiter_.attach(weights_.data_condition());
    waiter_.attach(shutdown_.condition());
    if (o.exploration_from_trainer) demand_.emplace(dds_, "policy " + o.ns);
    dds_.enable();  // every endpoint exists (DdsParticipantOptions::enabled)
  }

  int run() {
    spdlog::info(
        "policy {}: up ({}, weights {} version {}: {} actor, {} inputs, {} actions; task {} at {} Hz, "
        "a tick every {} physics steps, action scale {} m)",
        o_.ns, o_.lockstep ? "lockstep" : "real time", o_.weights, version_, architecture_name(actor_.spec),
        actor_.spec.step_input_dim, actor_.spec.output_dim, task_config_.airframe, task_config_.policy_rate_hz,
        period_steps_, task_config_.action_scale_m);
    const int rc = answer_states(
        waiter_, pending_, o_.lockstep, shutdown_, [&] { drain(); }, [&](const DroneStateMsg& s) { return answer(s); },
        [&](const DroneStateMsg& s) { resend(s); });
    if (rc != 0 && !shutdown_.requested()) return rc;
    spdlog::info(
        "policy {}: {} setpoints published, weights version {} ({} accepted, {} rejected), {} samples rejected", o_.ns,
        published_, version_, weights_accepted_, weights_rejected_, reject_log_.count());
    return rc;
  }

 private:
  // Weights first: weights acknowledged before a state was published are used for that state.
  void drain() {
    drain_weights();
    msg::LandingGoal_ g;
    while (goals_.take(g) == TakeResult::kSample) {
      if (const std::string why = check(g); !why.empty()) {
        reject_log_.reject("landing_goal of episode " + std::to_string(g.episode_id()) + ": " + why);
        continue;
      }
      goals_by_episode_[g.episode_id()] = g;
    }
    DroneStateMsg s;
    while (states_.take(s) == TakeResult::kSample) {
      if (const std::string why = check(s, rotor_count_); !why.empty()) {
        reject_log_.reject("observed_state step " + std::to_string(s.step()) + ": " + why);
        continue;
      }
      if (s.step() % period_steps_ != 0 && o_.lockstep) continue;  // not a tick: control holds the setpoint
      pending_.push_back(s);
    }
  }

  void drain_weights() {
    PolicyWeightsMsg w;
    while (weights_.take(w) == TakeResult::kSample) {
      training::ActorSnapshot candidate;
      DecodedWeights decoded;
      const std::string why = accept_weights(w, actor_.spec, version_, decoded);
      if (!why.empty()) {
        ++weights_rejected_;
        reject_log_.reject("policy_weights version " + std::to_string(w.version()) + " rejected: " + why);
        continue;
      }
      actor_.params = std::move(decoded.params);
      runner_ = std::make_unique<training::ActorRunner>(actor_, episode_noise_, rng_);
      version_ = decoded.version;
      ++weights_accepted_;
      spdlog::info("policy {}: weights version {} accepted ({} parameters)", o_.ns, version_, actor_.params.size());
    }
  }

  // Blocks (WaitSet) until the goal of `episode` is here; real time does not wait. False on
  // timeout or shutdown.
  bool wait_goal(std::uint64_t episode) {
    const auto have_goal = [&] { return goals_by_episode_.count(episode) != 0; };
    if (!o_.lockstep) return have_goal();
    const WaitOutcome w = waiter_.wait_until(
        have_goal, [&] { drain(); }, deadline_in(o_.wait_timeout_s), shutdown_);
    if (w == WaitOutcome::kTimeout) {
      spdlog::error("policy {}: no landing_goal for episode {} within {} s", o_.ns, episode, o_.wait_timeout_s);
    }
    return w == WaitOutcome::kReady;
  }

  int answer(const DroneStateMsg& s) {
    const std::uint64_t k = s.step();
    const EpisodeChange change = follow_episode(s, followed_, o_.lockstep, reject_log_);
    episode_id_ = followed_.id;
    if (change == EpisodeChange::kOld) return 0;
    if (change == EpisodeChange::kNew) {
      // A new episode: a_{t−1} = 0 (LandingTask::reset), a fresh recurrent window (and a fresh
      // perturbed actor under parameter noise, as in-process).
      // With --exploration-from-trainer: the exploration the trainer asks for now, its noise-free
      // coin drawn here, as an in-process episode's (trainer_demand_message.h).
      const std::optional<TrainerDemandMsg>* demand = demand_ ? &demand_->latest() : nullptr;
      if (demand != nullptr && demand->has_value()) episode_noise_ = episode_exploration(**demand, rng_);
      if (episode_noise_.parameter_noise_sigma > 0 || demand != nullptr) {
        runner_ = std::make_unique<training::ActorRunner>(actor_, episode_noise_, rng_);
      }
      runner_->reset();
      a_prev_.setZero();
      last_tick_.reset();
      base_planned_ = false;
      goals_by_episode_.erase(goals_by_episode_.begin(), goals_by_episode_.lower_bound(episode_id_));
    }
    if (!o_.lockstep && last_tick_ && k < *last_tick_ + period_steps_) return 0;  // real time: not yet
    if (!wait_goal(episode_id_)) {
      if (!o_.lockstep) return 0;  // real time: no goal yet, skip this state
      return shutdown_.requested() ? 0 : 2;
    }
    const Eigen::VectorXd g = goal_of(goals_by_episode_.at(episode_id_));
    const physics::RigidBodyState state = body_state(s);
    // Features [p, v, q (w, x, y, z), ω, a_{t−1}, t (, a_demo)] → the task's observation
    // (training/landing_rules.h), then the deterministic actor as the benchmark runs it. The
    // clock: policy ticks since the start.
    const std::uint64_t tick = k / period_steps_;
    Eigen::Vector2d a_demo = Eigen::Vector2d::Zero();
    if (task_config_.residual) {
      // Residual mode (LandingTask): the perching demonstrator planned from the episode's first
      // state, its action in the state seen now, corrected by the actor.
      if (!base_planned_) {
        base_.reset(state.p_WB_W, g.segment<3>(training::GoalLayout::kPosition),
                    g.segment<3>(training::GoalLayout::kZAxis));
        base_planned_ = true;
      }
      a_demo = base_.act(state, static_cast<double>(tick) / task_config_.policy_rate_hz);
    }
    features_ =
        training::task_features(task_config_, state, a_prev_, training::episode_clock_s(task_config_, tick), a_demo);
    training::task_observation(task_config_, features_, g, obs_);
    const Eigen::VectorXd raw = runner_->act(g, obs_, rng_);
    // LandingTask::step: clip (residual: onto a_demo), remember as a_{t−1}, position form at the state of the tick.
    const Eigen::Vector2d a_raw(raw[0], raw[1]);
    const Eigen::Vector2d a = task_config_.residual
                                  ? training::residual_action(a_demo, a_raw, task_config_.residual_scale)
                                  : control::clip_action(a_raw);
    a_prev_ = a;
    const control::PositionSetpoint sp = control::action_to_setpoint(a, state, action_params_);
    PositionSetpointMsg& m = setpoint_msg_;
    to_msg(sp, m);
    m.episode_id(episode_id_);
    m.step(k);
    m.action({a[0], a[1]});
    m.weights_version(version_);
    if (!setpoints_.write(m)) spdlog::warn("policy {}: position_setpoint of step {} not published", o_.ns, k);
    ++published_;
    last_tick_ = k;
    return 0;
  }

  // The twin re-sent the state answered last (its handshake): the same setpoint once more.
  void resend(const DroneStateMsg& s) {
    if (published_ == 0 || setpoint_msg_.episode_id() != s.episode_id() || setpoint_msg_.step() != s.step()) return;
    if (!setpoints_.write(setpoint_msg_))
      spdlog::warn("policy {}: position_setpoint of step {} not re-sent", o_.ns, setpoint_msg_.step());
  }

  PolicyParticipantOptions o_;
  ShutdownSignal& shutdown_;
  training::TaskConfig task_config_;
  std::size_t rotor_count_ = 0;
  DdsParticipant dds_;
  DdsReader<msg::DroneState_PubSubType> states_;
  DdsReader<msg::LandingGoal_PubSubType> goals_;
  DdsReader<msg::PolicyWeights_PubSubType> weights_;
  DdsWriter<msg::PositionSetpoint_PubSubType> setpoints_;
  DdsWaiter waiter_;
  RejectLog reject_log_;

  training::ActorSnapshot actor_;
  std::unique_ptr<training::ActorRunner> runner_;
  training::ExplorationNoise episode_noise_;   // this episode's exploration
  std::optional<TrainerDemandReader> demand_;  // --exploration-from-trainer
  std::mt19937_64 rng_{0};                     // exploration draws (the deterministic actor draws nothing from it)
  std::uint64_t version_ = 0;
  std::uint64_t period_steps_ = 1;
  control::PolicyActionParams action_params_;

  std::deque<DroneStateMsg> pending_;
  std::map<std::uint64_t, msg::LandingGoal_> goals_by_episode_;
  FollowedEpisode followed_;  // the episode (and its newest step) the states belong to
  std::uint64_t episode_id_ = 0;
  std::optional<std::uint64_t> last_tick_;
  Eigen::Vector2d a_prev_ = Eigen::Vector2d::Zero();
  control::PerchingDemonstrator base_;  // residual mode: the base policy (TaskConfig::residual)
  bool base_planned_ = false;
  Eigen::VectorXd features_;
  Eigen::VectorXd obs_;
  PositionSetpointMsg setpoint_msg_;
  std::uint64_t published_ = 0;
  std::uint64_t weights_accepted_ = 0;
  std::uint64_t weights_rejected_ = 0;
};

}  // namespace

int run_policy_participant(const PolicyParticipantOptions& options, ShutdownSignal& shutdown) {
  options.validate();
  PolicyRunner runner(options, shutdown);
  return runner.run();
}

int publish_weights_file(const WeightsPublishOptions& o, ShutdownSignal& shutdown) {
  o.validate();
  const PolicyWeightsMsg m = weights_file_message(o.weights, o.version);
  DdsParticipant dds({o.domain_id, "perch_policy_weights_publisher", "trainer"});
  DdsWriter<msg::PolicyWeights_PubSubType> writer(dds, shared_topic(kPolicyWeightsTopic), "latched_writer");
  DdsWaiter waiter;
  waiter.attach(writer.events_condition());
  waiter.attach(shutdown.condition());
  const auto deadline = deadline_in(o.timeout_s);
  // The events condition only wakes: reset after each wake-up, then count the matched readers.
  switch (waiter.wait_until([&] { return writer.matched_readers() >= o.expected_readers; },
                            [&] { writer.events_condition().set_trigger_value(false); }, deadline, shutdown)) {
    case WaitOutcome::kReady: break;
    case WaitOutcome::kShutdown: return 128 + shutdown.signal_number();
    case WaitOutcome::kTimeout:
      spdlog::error("policy weights: {} of {} readers matched within {} s", writer.matched_readers(),
                    o.expected_readers, o.timeout_s);
      return 3;
  }
  if (!writer.write(m)) {
    spdlog::error("policy weights: DDS refused the sample of version {}", o.version);
    return 3;
  }
  const double left_s = std::max(0.001, std::chrono::duration<double>(deadline - Clock::now()).count());
  const eprosima::fastrtps::Duration_t ack(left_s);
  if (o.expected_readers > 0 &&
      writer.raw().wait_for_acknowledgments(ack) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
    spdlog::error("policy weights: version {} not acknowledged by every reader within {} s", o.version, o.timeout_s);
    return 3;
  }
  spdlog::info("policy weights: published {} as version {} ({} bytes, {} readers)", o.weights, o.version,
               m.blob().size(), writer.matched_readers());
  return 0;
}

}  // namespace perch::twin
