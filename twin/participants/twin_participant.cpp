#include "twin/participants/twin_participant.h"

#include <chrono>
#include <cmath>
#include <optional>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "control/geometric_controller.h"
#include "perch_msgs/DroneStatePubSubTypes.h"
#include "perch_msgs/LandingGoalPubSubTypes.h"
#include "perch_msgs/RotorCommandPubSubTypes.h"
#include "perch_msgs/TwinControlPubSubTypes.h"
#include "physics/airframe.h"
#include "physics/dynamics_params.h"
#include "training/landing_rules.h"
#include "twin/dds/dds_convert.h"
#include "twin/dds/dds_endpoint.h"
#include "twin/dds/dds_names.h"
#include "twin/dds/dds_waiter.h"
#include "twin/participants/episode_spec.h"
#include "twin/participants/safe_state_watchdog.h"
#include "twin/participants/task_episode_rules.h"
#include "twin/participants/trainer_demand_reader.h"
#include "twin/participants/twin_episode_stream.h"
#include "twin/participants/twin_log.h"
#include "twin/participants/twin_state_publisher.h"

namespace perch::twin {

namespace msg = perch_msgs::msg::dds_;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

namespace {

enum class Wait { kGot, kTimeout, kShutdown, kInterrupted };

class TwinRunner {
 public:
  TwinRunner(const TwinParticipantOptions& o, ShutdownSignal& shutdown)
      : o_(o),
        shutdown_(shutdown),
        twin_(make_twin(o)),
        watchdog_(twin_.nominal_airframe(), control::load_controller_params_by_name(o.airframe),
                  SafeStateParams{o.command_timeout_s, o.safe_descent_mps, o.hold_after_s}),
        dds_(disabled_until_enable({o.domain_id, "perch_twin_" + o.ns, "twin"})),
        states_(dds_, o.ns),
        goal_writer_(dds_, set_topic(o.ns, kLandingGoalTopic), "latched_writer"),
        commands_(dds_, set_topic(o.ns, kRotorCommandTopic), "flight_reader"),
        control_(dds_, set_topic(o.ns, kTwinControlTopic), "latched_reader"),
        reject_log_("twin " + o.ns) {
    if (o.stream_episodes) stream_.emplace(o.domain_id, o.ns);
    if (o.await_demand || o.learning_episodes) demand_.emplace(dds_, "twin " + o.ns);  // learning: its scale
    waiter_.attach(commands_.data_condition());
    waiter_.attach(control_.data_condition());
    waiter_.attach(shutdown_.condition());
    rotor_count_ = twin_.nominal_airframe().rotors.size();
    rtt_us_.reserve(static_cast<std::size_t>(o.physics.time_limit_s / o.physics.dt_s) + 16);
    command_ = twin_.rotor_speeds();
    dds_.enable();  // every endpoint exists (DdsParticipantOptions::enabled)
  }

  // Before the participant is destroyed: let trainers receive (and repair) the whole stream; say
  // how long the set waited for its trainer (--await-demand).
  void finish() {
    if (stream_) stream_->flush(o_.expected_trainers);
    if (o_.await_demand) spdlog::info("twin {}: waited {:.1f} s for the trainer's demand", o_.ns, demand_->waited_s());
  }

  int run(std::vector<TwinEpisodeSummary>* summaries) {
    int self_driven = 0;
    for (;;) {
      std::optional<EpisodeSpec> spec;
      if (pending_reset_) {
        spec = std::move(pending_reset_);
        pending_reset_.reset();
      } else if (self_driven < o_.episodes) {
        if (!wait_for_peers()) return shutdown_.requested() ? exit_code_on_shutdown() : 3;
        if (o_.await_demand && !demand_->wait_for_data(shutdown_, episode_id_ + 1)) return exit_code_on_shutdown();
        spec = self_driven_spec(self_driven++, o_.seed, o_.randomize_dynamics, o_.start_p_WB_W, o_.task,
                                o_.plate_angle_rad, o_.learning_episodes);
      } else if (o_.episodes > 0) {
        return 0;  // self-driven episodes done
      } else {
        // Idle: wait for a TwinControl RESET (or shutdown).
        while (!pending_reset_ && !shutdown_.requested()) {
          (void)waiter_.wait(1s);
          drain_control();
          drain_commands_discard();
        }
        if (shutdown_.requested()) return exit_code_on_shutdown();
        continue;
      }
      start_episode(*spec);
      const int rc = o_.clock == TwinClock::kLockstep ? run_lockstep() : run_realtime();
      if (summaries != nullptr) summaries->push_back(summary_);
      if (rc != 0) return rc;
      if (shutdown_.requested()) return exit_code_on_shutdown();
    }
  }

 private:
  static physics::Twin make_twin(const TwinParticipantOptions& o) {
    physics::SceneParams scene;
    // Task episodes set their plate at each reset, on a twin built level as LandingTask's is.
    scene.plate_angle_rad = o.task ? 0.0 : o.plate_angle_rad;
    return physics::Twin(physics::load_airframe_by_name(o.airframe), scene, o.physics);
  }

  int exit_code_on_shutdown() const { return shutdown_.signal_number() == 0 ? 0 : 128 + shutdown_.signal_number(); }

  // Waits until the set's readers and the command writer have matched (discovery), so that the
  // first state is not written into the void. Returns false on timeout or shutdown.
  bool wait_for_peers() {
    DdsWaiter w;
    states_.attach_events(w);
    w.attach(commands_.events_condition());
    w.attach(shutdown_.condition());
    const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                             std::chrono::duration<double>(o_.discovery_timeout_s));
    const auto trainers = [&] { return stream_ ? stream_->matched_trainers() : 0; };
    if (episode_id_ > 0 && trainers() < o_.expected_trainers)  // gone (killed, or resuming): wait
      spdlog::info("twin {}: waiting for a trainer before episode {}", o_.ns, episode_id_ + 1);
    while (states_.matched_readers() < o_.expected_readers || commands_.matched_writers() < 1 ||
           trainers() < o_.expected_trainers) {
      if (shutdown_.requested()) return false;
      if (Clock::now() > deadline) {
        spdlog::error(
            "twin {}: discovery timeout: {} of {} state readers (drone_state + observed_state), {} rotor_command "
            "writers, {} of {} "
            "trainers after {} s",
            o_.ns, states_.matched_readers(), o_.expected_readers, commands_.matched_writers(), trainers(),
            o_.expected_trainers, o_.discovery_timeout_s);
        return false;
      }
      states_.clear_events();
      commands_.events_condition().set_trigger_value(false);
      (void)w.wait(100ms);
    }
    return true;
  }

  void start_episode(const EpisodeSpec& spec) {
    if (spec.plate_angle_rad) twin_.set_plate_angle(*spec.plate_angle_rad);
    const physics::DynamicsParams mu = episode_mu(spec);
    twin_.reset(spec.s0, mu);
    const std::uint64_t observation_seed = spec.observation_seed.value_or(observation_seed_of_episode(spec.seed));
    states_.reset(mu, twin_.state(), observation_seed);
    // At a learning episode's goal only with the trainer's scale (TaskEpisodeRules).
    std::optional<double> scale;
    if (demand_ && demand_->latest()) scale = demand_->latest()->tolerance_scale();
    rules_ = TaskEpisodeRules(o_.task, spec, twin_, scale);
    episode_id_ = spec.episode_id;
    max_steps_ = spec.max_steps;
    command_ = twin_.rotor_speeds();
    summary_ = {};
    summary_.episode_id = episode_id_;

    const msg::LandingGoal_ goal = episode_goal(spec, twin_);
    if (!goal_writer_.write(goal))
      spdlog::warn("twin {}: landing goal of episode {} not published", o_.ns, episode_id_);
    goal_msg_ = goal;
    if (stream_) stream_->start(episode_id_, spec.seed, mu, goal, rules_.perch_commit(), observation_seed);
    spdlog::info("twin {}: episode {} started (seed {}, {}, plate {:.4f} rad)", o_.ns, episode_id_, spec.seed,
                 mu.to_vector() == physics::DynamicsParams{}.to_vector() ? "nominal dynamics" : "randomized dynamics",
                 twin_.scene().plate_angle_rad);
  }

  // One physics step on; μ's observation channel takes the new true state (every physics step,
  // so its latency counts physics steps as in training/landing_task.cpp).
  physics::StepStatus step_twin() {
    const physics::StepStatus st = twin_.step(command_);
    states_.push(twin_.state());
    return st;
  }

  void publish_state(std::uint8_t mode) { state_msg_ = &states_.publish(twin_, episode_id_, mode, o_.ns); }

  // The step record for trainers: state k (as published) with the command applied from k to k+1.
  void record_step(const RotorCommandMsg* cmd) {
    if (stream_) stream_->step(*state_msg_, command_, cmd);
  }

  void finish(const std::string& outcome) {
    const physics::JudgeReport& j = twin_.judge();
    summary_.steps = twin_.step_index();
    summary_.outcome = outcome;
    summary_.touchdown_speed_mps = j.touchdown_speed_mps;
    summary_.tilt_error_rad = j.tilt_error_rad;
    if (stream_) stream_->end(episode_id_, twin_.step_index(), outcome, j);
    log_episode_end(o_.ns, episode_id_, twin_, outcome);
    if (summary_.holds > 0)
      spdlog::info("twin {}: episode {}: {} holds on late commands", o_.ns, episode_id_, summary_.holds);
  }

  // TwinControl: RESET queues (or interrupts with) a new episode; SHUTDOWN ends the process.
  void drain_control() {
    msg::TwinControl_ c;
    while (control_.take(c) == TakeResult::kSample) {
      if (c.command() == msg::TWIN_CONTROL_SHUTDOWN) {
        spdlog::info("twin {}: shutdown requested over DDS", o_.ns);
        shutdown_.request();
        continue;
      }
      if (c.command() != msg::TWIN_CONTROL_RESET) {
        reject_log_.reject("twin_control: unknown command " + std::to_string(c.command()));
        continue;
      }
      std::string why;
      std::optional<EpisodeSpec> s = reset_spec(c, rotor_count_, last_reset_id_, why);
      if (!s) {
        reject_log_.reject("twin_control: " + why);
        continue;
      }
      last_reset_id_ = c.episode_id();
      pending_reset_ = std::move(*s);
    }
  }

  void drain_commands_discard() {
    RotorCommandMsg c;
    while (commands_.take(c) == TakeResult::kSample) {
    }
  }

  // Lockstep: blocks until the command for step k arrives. The first command of an episode (step
  // 0) answers start_episode()'s handshake: until it arrives, the goal and state 0 are written
  // again every kHandshakeRepeat, because with Fast DDS 2.9 a sample written a moment after its
  // writer matched sometimes never reaches the reader (cf. eProsima/Fast-DDS#3822), on any link
  // of the first exchange (docs/dds.md). Control and policy keep an episode's newest goal; in
  // lockstep they re-send their answer to a repeated state instead of answering it again
  // (state_answering.h). Lockstep re-sends state 0 as first written (the same noise); real time
  // publishes the current state. An exact copy of the command last accepted is dropped silently;
  // anything else goes through check() and is rejected with its reason.
  static constexpr auto kHandshakeRepeat = std::chrono::milliseconds(50);

  // A re-sent answer (see above): an exact copy of the command last accepted in this episode,
  // which `out` holds (taken in this call, or at k > 0 the previous step's: run_lockstep passes
  // the same message every step).
  bool is_resend(const RotorCommandMsg& c, std::uint64_t k, bool got, const RotorCommandMsg& out) const {
    return (got || k > 0) && c.episode_id() == episode_id_ && c == out;
  }

  Wait wait_command(std::uint64_t k, RotorCommandMsg& out) {
    const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                             std::chrono::duration<double>(o_.lockstep_timeout_s));
    const bool handshake = k == 0;
    auto next_repeat = Clock::now() + kHandshakeRepeat;
    int repeats = 0;
    for (;;) {
      bool got = false;
      RotorCommandMsg c;
      while (commands_.take(c) == TakeResult::kSample) {
        if (is_resend(c, k, got, out)) continue;
        if (got) {
          reject_log_.reject("rotor_command for step " + std::to_string(c.step()) + " after the one for step " +
                             std::to_string(k));
          continue;
        }
        if (const std::string why = check(c, episode_id_, k, k, rotor_count_); !why.empty()) {
          reject_log_.reject(why);
          continue;
        }
        out = c;
        got = true;
      }
      if (got) {
        if (repeats > 0) {
          spdlog::info("twin {}: first rotor_command of episode {} after {} re-sends of the goal and state 0", o_.ns,
                       episode_id_, repeats);
        }
        return Wait::kGot;
      }
      drain_control();
      if (shutdown_.requested()) return Wait::kShutdown;
      if (pending_reset_) return Wait::kInterrupted;
      auto now = Clock::now();
      if (now >= deadline) return Wait::kTimeout;
      if (handshake && now >= next_repeat) {
        if (!goal_writer_.write(goal_msg_))
          spdlog::warn("twin {}: landing goal of episode {} not re-sent", o_.ns, episode_id_);
        if (o_.clock == TwinClock::kRealtime) {
          publish_state(msg::TWIN_MODE_REALTIME);
        } else {
          states_.republish(o_.ns);
        }
        ++repeats;
        next_repeat = now + kHandshakeRepeat;
      }
      now = Clock::now();
      (void)waiter_.wait(handshake ? std::min(deadline, next_repeat) - now : deadline - now);
    }
  }

  bool ended(physics::StepStatus st) const {
    return st != physics::StepStatus::kRunning || (max_steps_ != 0 && twin_.step_index() >= max_steps_) ||
           rules_.ends(twin_);
  }

  std::string outcome_of(physics::StepStatus st) const {
    if (st == physics::StepStatus::kDiverged) return "diverged";
    if (st == physics::StepStatus::kRejectedCommand) return "rejected_command";
    // A learning end first: a judge's verdict on the step after it would make the source end the
    // rows terminal at a state that the trainer's tighter scale may not count as the goal.
    if (rules_.ends(twin_)) return rules_.end_reason();
    if (twin_.judge().outcome == physics::Outcome::kInFlight) return "timeout";
    return physics::to_string(twin_.judge().outcome);
  }

  int run_lockstep() {
    RotorCommandMsg cmd;
    rtt_us_.clear();
    const auto episode_start = Clock::now();
    for (;;) {
      const auto t_out = Clock::now();
      publish_state(msg::TWIN_MODE_LOCKSTEP);
      switch (wait_command(twin_.step_index(), cmd)) {
        case Wait::kGot:
          rtt_us_.push_back(std::chrono::duration<float, std::micro>(Clock::now() - t_out).count());
          break;
        case Wait::kTimeout:
          spdlog::error("twin {}: no rotor_command for step {} within {} s: aborting (is the control participant up?)",
                        o_.ns, twin_.step_index(), o_.lockstep_timeout_s);
          finish("aborted");
          return 2;
        case Wait::kShutdown:
        case Wait::kInterrupted: finish("aborted"); return 0;
      }
      command_ = Eigen::Map<const Eigen::VectorXd>(cmd.rotor_speed_radps().data(),
                                                   static_cast<Eigen::Index>(cmd.rotor_speed_radps().size()));
      command_ = rules_.command(command_);  // the perch commit: motors cut
      record_step(&cmd);
      const physics::StepStatus st = step_twin();
      rules_.after_step(twin_);
      if (ended(st)) {
        log_lockstep_timing(o_.ns, rtt_us_, Clock::now() - episode_start);
        finish(outcome_of(st));
        return 0;
      }
    }
  }

  // Real time: takes every fresh command, keeps the newest. Returns true if one was accepted.
  bool drain_commands_realtime(std::uint64_t k) {
    const auto window =
        static_cast<std::uint64_t>(std::ceil(o_.command_timeout_s / o_.physics.dt_s * o_.realtime_rate));
    const std::uint64_t lo = k > window ? k - window : 0;
    bool got = false;
    RotorCommandMsg c;
    while (commands_.take(c) == TakeResult::kSample) {
      if (const std::string why = check(c, episode_id_, lo, k, rotor_count_); !why.empty()) {
        reject_log_.reject(why);
        continue;
      }
      last_cmd_ = c;
      got = true;
    }
    if (got) watchdog_.command_arrived(Clock::now(), liveliness());
    return got;
  }

  WriterLiveliness liveliness() const { return {commands_.liveliness_lost(), commands_.alive_writers()}; }

  // Real time: the first command starts the clock (control is up). Nothing when it came, else the
  // exit code to return.
  std::optional<int> wait_first_command() {
    publish_state(msg::TWIN_MODE_REALTIME);
    switch (wait_command(0, last_cmd_)) {
      case Wait::kGot: watchdog_.command_arrived(Clock::now(), liveliness()); return std::nullopt;
      case Wait::kTimeout:
        spdlog::error("twin {}: no first rotor_command within {} s", o_.ns, o_.lockstep_timeout_s);
        finish("aborted");
        return 2;
      default: finish("aborted"); return 0;
    }
  }

  static constexpr std::uint64_t kHoldsLogged = 3;  // per episode

  // Real time: the watchdog's decision for this step (safe_state_watchdog.h), logged when it changes.
  void watch() {
    switch (watchdog_.update(Clock::now(), liveliness(), twin_.state())) {
      case SafeStateWatchdog::Change::kEntered:
        ++summary_.safe_state_entries;
        spdlog::warn(
            "twin {}: watchdog: {} → safe state (controlled descent at {} m/s holding x={:.2f}, y={:.2f}; "
            "{} of {} command writers alive)",
            o_.ns, watchdog_.reason(), o_.safe_descent_mps, watchdog_.descent().hold_xy_W().x(),
            watchdog_.descent().hold_xy_W().y(), commands_.alive_writers(), commands_.matched_writers());
        break;
      case SafeStateWatchdog::Change::kResumed:
        spdlog::info("twin {}: fresh rotor_command (step {}): resumed", o_.ns, last_cmd_.step());
        break;
      case SafeStateWatchdog::Change::kHoldStarted:
        if (++summary_.holds <= kHoldsLogged) {
          spdlog::info("twin {}: rotor_command over {:.0f} ms late: holding position{}", o_.ns, o_.hold_after_s * 1e3,
                       summary_.holds == kHoldsLogged ? " (further holds of this episode are only counted)" : "");
        }
        break;
      case SafeStateWatchdog::Change::kHoldEnded: break;
      case SafeStateWatchdog::Change::kNone: break;
    }
  }

  // Sleeps until `next`; wake-ups on commands in between only store them. False on a reset.
  bool pace_until(Clock::time_point next) {
    while (Clock::now() < next && !shutdown_.requested()) {
      (void)waiter_.wait(next - Clock::now());
      (void)drain_commands_realtime(twin_.step_index());
      drain_control();
      if (pending_reset_) return false;
    }
    return true;
  }

  int run_realtime() {
    using Dur = Clock::duration;
    const auto period =
        std::chrono::duration_cast<Dur>(std::chrono::duration<double>(o_.physics.dt_s / o_.realtime_rate));
    watchdog_.reset();
    if (const std::optional<int> rc = wait_first_command()) return *rc;
    auto next = Clock::now();
    for (;;) {
      (void)drain_commands_realtime(twin_.step_index());
      drain_control();
      if (shutdown_.requested() || pending_reset_) {
        finish("aborted");
        return 0;
      }
      watch();
      const bool safe = watchdog_.safe();
      const bool own = safe || watchdog_.holding();  // the twin flies itself: descent or hold
      if (own) {
        command_ = watchdog_.descent_command(twin_.state(), o_.physics.dt_s);
      } else {
        command_ = Eigen::Map<const Eigen::VectorXd>(last_cmd_.rotor_speed_radps().data(),
                                                     static_cast<Eigen::Index>(last_cmd_.rotor_speed_radps().size()));
      }
      command_ = rules_.command(command_);  // the perch commit: motors cut
      record_step(own ? nullptr : &last_cmd_);
      const physics::StepStatus st = step_twin();
      rules_.after_step(twin_);
      publish_state(safe ? msg::TWIN_MODE_SAFE : msg::TWIN_MODE_REALTIME);
      if (ended(st)) {
        finish(outcome_of(st));
        return 0;
      }
      next += period;
      const auto now = Clock::now();
      if (now > next + 50 * period) {
        spdlog::warn("twin {}: {:.1f} ms behind the wall clock; skipping ahead", o_.ns,
                     std::chrono::duration<double, std::milli>(now - next).count());
        next = now;
      }
      (void)pace_until(next);
    }
  }

  TwinParticipantOptions o_;
  ShutdownSignal& shutdown_;
  physics::Twin twin_;
  SafeStateWatchdog watchdog_;  // real time: command age and liveliness → the safe state
  TaskEpisodeRules rules_;      // task episodes: the perch commit, or where a learning episode ends
  DdsParticipant dds_;
  TwinStatePublisher states_;  // drone_state and observed_state (μ's observation channel)
  DdsWriter<msg::LandingGoal_PubSubType> goal_writer_;
  DdsReader<msg::RotorCommand_PubSubType> commands_;
  DdsReader<msg::TwinControl_PubSubType> control_;
  std::optional<TwinEpisodeStream> stream_;    // on a DDS participant of its own (see its header)
  std::optional<TrainerDemandReader> demand_;  // episodes only while the trainer wants data; learning goal's scale
  DdsWaiter waiter_;
  RejectLog reject_log_;

  std::size_t rotor_count_ = 0;
  std::uint64_t episode_id_ = 0;
  std::uint64_t max_steps_ = 0;
  std::uint64_t last_reset_id_ = 0;
  std::optional<EpisodeSpec> pending_reset_;
  Eigen::VectorXd command_;
  const DroneStateMsg* state_msg_ = nullptr;  // the last drone_state published
  TwinEpisodeSummary summary_;
  std::vector<float> rtt_us_;   // lockstep: state k out → command k in, µs, per step
  msg::LandingGoal_ goal_msg_;  // the running episode's goal, as published (re-sent in the handshake)
  RotorCommandMsg last_cmd_;    // real time: the newest accepted command
};

}  // namespace

int run_twin_participant(const TwinParticipantOptions& options, ShutdownSignal& shutdown,
                         std::vector<TwinEpisodeSummary>* summaries) {
  options.validate();
  TwinRunner runner(options, shutdown);
  const int rc = runner.run(summaries);
  runner.finish();
  return rc;
}

}  // namespace perch::twin
