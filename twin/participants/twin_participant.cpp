#include "twin/participants/twin_participant.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <random>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "control/geometric_controller.h"
#include "control/safe_descent.h"
#include "perch_msgs/DroneStatePubSubTypes.h"
#include "perch_msgs/LandingGoalPubSubTypes.h"
#include "perch_msgs/RotorCommandPubSubTypes.h"
#include "perch_msgs/TwinControlPubSubTypes.h"
#include "physics/airframe.h"
#include "physics/dynamics_params.h"
#include "twin/dds/dds_convert.h"
#include "twin/dds/dds_endpoint.h"
#include "twin/dds/dds_names.h"
#include "twin/dds/dds_waiter.h"
#include "twin/dds/episode_stream.h"
#include "training/landing_rules.h"

namespace perch::twin {

namespace msg = perch_msgs::msg::dds_;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

void TwinParticipantOptions::validate() const {
  const auto bad = [](const std::string& what) { throw std::invalid_argument("twin: " + what); };
  validate_namespace(ns);
  validate_domain_id(domain_id);
  if (!(std::abs(plate_angle_rad) < M_PI / 2)) bad("plate angle must be in (-pi/2, pi/2) rad, got " + std::to_string(plate_angle_rad));
  if (episodes < 0) bad("episodes must be >= 0, got " + std::to_string(episodes));
  if (!start_p_WB_W.allFinite()) bad("start position must be finite");
  if (expected_readers < 1) bad("expected readers must be >= 1, got " + std::to_string(expected_readers));
  if (expected_trainers < 0) bad("expected trainers must be >= 0, got " + std::to_string(expected_trainers));
  if (expected_trainers > 0 && !stream_episodes) bad("expected trainers need the episode stream (drop --no-stream)");
  if (!(discovery_timeout_s > 0)) bad("discovery timeout must be > 0 s, got " + std::to_string(discovery_timeout_s));
  if (!(lockstep_timeout_s > 0)) bad("lockstep timeout must be > 0 s, got " + std::to_string(lockstep_timeout_s));
  if (!(realtime_rate > 0 && realtime_rate <= 100)) bad("realtime rate must be in (0, 100], got " + std::to_string(realtime_rate));
  if (!(command_timeout_s > 0)) bad("command timeout must be > 0 s, got " + std::to_string(command_timeout_s));
  if (!(safe_descent_mps > 0)) bad("safe descent speed must be > 0 m/s, got " + std::to_string(safe_descent_mps));
}

void TwinParticipantOptions::with_task(const training::TaskConfig& task_config) {
  task = task_config;
  airframe = task_config.airframe;
  physics = training::task_twin_options(task_config);
}

namespace {

/// What starts an episode: from a TwinControl RESET or self-driven.
struct EpisodeSpec {
  std::uint64_t episode_id = 0;
  std::uint64_t seed = 0;
  bool randomize = false;
  std::uint64_t max_steps = 0;  // 0: the twin's time limit only
  physics::RigidBodyState s0;
  std::optional<double> plate_angle_rad;
  // Goal; when absent, the landing point of the plate with z along its normal, at rest.
  std::optional<msg::LandingGoal_> goal;
  std::optional<physics::DynamicsParams> mu;  // given μ (task episodes) instead of a draw
  std::optional<training::Goal> commit_goal;  // task episodes: the perch commit's goal
};

enum class Wait { kGot, kTimeout, kShutdown, kInterrupted };

class TwinRunner {
 public:
  TwinRunner(const TwinParticipantOptions& o, ShutdownSignal& shutdown)
      : o_(o),
        shutdown_(shutdown),
        twin_(make_twin(o)),
        safe_descent_(twin_.nominal_airframe(), control::load_controller_params_by_name(o.airframe),
                      control::SafeDescentParams{o.safe_descent_mps}),
        dds_({o.domain_id, "perch_twin_" + o.ns}),
        // Real time: no data sharing, so a killed control cannot leave a pool lock behind that
        // terminates the twin (idl/qos_profiles.xml, realtime_*).
        state_writer_(dds_, set_topic(o.ns, kDroneStateTopic),
                      o.clock == TwinClock::kRealtime ? "realtime_writer" : "lockstep_writer"),
        goal_writer_(dds_, set_topic(o.ns, kLandingGoalTopic), "latched_writer"),
        commands_(dds_, set_topic(o.ns, kRotorCommandTopic),
                  o.clock == TwinClock::kRealtime ? "realtime_reader" : "lockstep_reader"),
        control_(dds_, set_topic(o.ns, kTwinControlTopic), "latched_reader"),
        reject_log_("twin " + o.ns) {
    if (o.stream_episodes) stream_.emplace(dds_, o.ns);
    waiter_.attach(commands_.data_condition());
    waiter_.attach(control_.data_condition());
    waiter_.attach(shutdown_.condition());
    rotor_count_ = twin_.nominal_airframe().rotors.size();
    rtt_us_.reserve(static_cast<std::size_t>(o.physics.time_limit_s / o.physics.dt_s) + 16);
    command_ = twin_.rotor_speeds();
  }

  // Before the participant is destroyed: let trainers receive (and repair) the whole stream.
  void flush_stream() {
    if (stream_ && stream_->matched_trainers() > 0 && !stream_->wait_delivered(std::chrono::milliseconds(5000))) {
      spdlog::warn("twin {}: episode stream not acknowledged by every trainer within 5 s", o_.ns);
    }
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
        spec = self_driven_spec(self_driven++);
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

  EpisodeSpec self_driven_spec(int i) const {
    EpisodeSpec s;
    s.episode_id = static_cast<std::uint64_t>(i) + 1;
    s.seed = o_.seed + static_cast<std::uint64_t>(i);
    s.randomize = o_.randomize_dynamics;
    s.s0.p_WB_W = o_.start_p_WB_W;
    if (o_.task) {
      // The benchmark episode's start (training/landing_rules.h).
      const training::TaskEpisodeStart t = training::benchmark_episode_start(*o_.task, o_.plate_angle_rad, s.seed);
      s.s0 = t.s0;
      s.mu = t.mu;
      s.plate_angle_rad = t.plate_angle_rad;
      s.max_steps = t.max_physics_steps;
      msg::LandingGoal_ g;
      to_msg(t.goal, g);
      s.goal = g;
      s.commit_goal = t.goal;
    }
    return s;
  }

  // Waits until the set's readers and the command writer have matched (discovery), so that the
  // first state is not written into the void. Returns false on timeout or shutdown.
  bool wait_for_peers() {
    DdsWaiter w;
    w.attach(state_writer_.events_condition());
    w.attach(commands_.events_condition());
    w.attach(shutdown_.condition());
    const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o_.discovery_timeout_s));
    const auto trainers = [&] { return stream_ ? stream_->matched_trainers() : 0; };
    while (state_writer_.matched_readers() < o_.expected_readers || commands_.matched_writers() < 1 ||
           trainers() < o_.expected_trainers) {
      if (shutdown_.requested()) return false;
      if (Clock::now() > deadline) {
        spdlog::error("twin {}: discovery timeout: {} of {} drone_state readers, {} rotor_command writers, {} of {} "
                      "trainers after {} s",
                      o_.ns, state_writer_.matched_readers(), o_.expected_readers, commands_.matched_writers(),
                      trainers(), o_.expected_trainers, o_.discovery_timeout_s);
        return false;
      }
      state_writer_.events_condition().set_trigger_value(false);
      commands_.events_condition().set_trigger_value(false);
      (void)w.wait(100ms);
    }
    return true;
  }

  void start_episode(const EpisodeSpec& spec) {
    if (spec.plate_angle_rad) twin_.set_plate_angle(*spec.plate_angle_rad);
    physics::DynamicsParams mu;
    if (spec.mu) {
      mu = *spec.mu;
    } else if (spec.randomize) {
      std::mt19937_64 rng(spec.seed);
      mu = physics::draw_dynamics(physics::RandomizationRanges{}, rng);
    }
    twin_.reset(spec.s0, mu);
    commit_ = spec.commit_goal && o_.task ? training::PerchCommit(*o_.task, *spec.commit_goal, twin_.nominal_airframe())
                                          : training::PerchCommit();
    episode_id_ = spec.episode_id;
    max_steps_ = spec.max_steps;
    command_ = twin_.rotor_speeds();
    summary_ = {};
    summary_.episode_id = episode_id_;

    msg::LandingGoal_ goal;
    if (spec.goal) {
      goal = *spec.goal;
    } else {
      const Eigen::Vector3d p = physics::landing_point_W(twin_.nominal_airframe(), twin_.plate());
      const Eigen::Vector3d n = twin_.plate().R_WP.col(2);
      goal.p_W({p.x(), p.y(), p.z()});
      goal.z_axis_W({n.x(), n.y(), n.z()});
    }
    goal.episode_id(episode_id_);
    goal.plate_angle_rad(twin_.scene().plate_angle_rad);
    if (!goal_writer_.write(goal)) spdlog::warn("twin {}: landing goal of episode {} not published", o_.ns, episode_id_);
    goal_msg_ = goal;
    if (stream_ && !stream_->publish_start(episode_id_, spec.seed, physics::DynamicsParams::names(), mu.to_vector(), &goal)) {
      spdlog::warn("twin {}: episode {} start event not published", o_.ns, episode_id_);
    }
    spdlog::info("twin {}: episode {} started (seed {}, {}, plate {:.4f} rad)", o_.ns, episode_id_, spec.seed,
                 spec.randomize ? "randomized dynamics" : "nominal dynamics", twin_.scene().plate_angle_rad);
  }

  void publish_state(std::uint8_t mode) {
    const auto k = twin_.step_index();
    state_msg_.episode_id(episode_id_);
    state_msg_.step(k);
    state_msg_.time_s(twin_.time_s());
    to_msg(twin_.state(), state_msg_);
    const Eigen::VectorXd& w = twin_.rotor_speeds();
    state_msg_.rotor_speed_radps().assign(w.data(), w.data() + w.size());
    const physics::ContactSummary& c = twin_.contacts();
    state_msg_.in_contact(c.feet_on_plate_mask != 0 || c.feet_on_other_mask != 0 || c.frame_on_plate ||
                          c.frame_on_other);
    state_msg_.twin_mode(mode);
    if (!state_writer_.write(state_msg_)) {
      spdlog::warn("twin {}: drone state of step {} not published", o_.ns, k);
    }
  }

  // The step record for trainers: state k (as published) with the command applied from k to k+1.
  void record_step(const RotorCommandMsg* cmd) {
    if (!stream_) return;
    step_msg_.episode_id(episode_id_);
    step_msg_.step(state_msg_.step());
    step_msg_.time_s(state_msg_.time_s());
    step_msg_.p_WB_W(state_msg_.p_WB_W());
    step_msg_.q_WB(state_msg_.q_WB());
    step_msg_.v_WB_W(state_msg_.v_WB_W());
    step_msg_.w_WB_B(state_msg_.w_WB_B());
    step_msg_.in_contact(state_msg_.in_contact());
    step_msg_.rotor_speed_cmd_radps().assign(command_.data(), command_.data() + command_.size());
    if (cmd != nullptr) {
      step_msg_.p_des_W(cmd->p_des_W());
      step_msg_.v_des_W(cmd->v_des_W());
      step_msg_.action(cmd->action());
      step_msg_.has_action(cmd->has_action());
    } else {
      step_msg_.p_des_W({0, 0, 0});
      step_msg_.v_des_W({0, 0, 0});
      step_msg_.action({0, 0});
      step_msg_.has_action(false);
    }
    if (!stream_->publish_step(step_msg_)) {
      spdlog::warn("twin {}: episode {} step {} not streamed", o_.ns, episode_id_, step_msg_.step());
    }
  }

  void finish(const std::string& outcome) {
    const physics::JudgeReport& j = twin_.judge();
    summary_.steps = twin_.step_index();
    summary_.outcome = outcome;
    summary_.touchdown_speed_mps = j.touchdown_speed_mps;
    summary_.tilt_error_rad = j.tilt_error_rad;
    if (stream_) {
      EpisodeEventMsg e;
      e.episode_id(episode_id_);
      e.step_count(twin_.step_index());
      e.outcome(outcome);
      const double nan = std::numeric_limits<double>::quiet_NaN();
      e.touchdown_speed_mps(j.touchdown_speed_mps < 0 ? nan : j.touchdown_speed_mps);
      e.tilt_error_rad(j.tilt_error_rad < 0 ? nan : j.tilt_error_rad);
      e.time_to_rest_s(j.time_to_rest_s < 0 ? nan : j.time_to_rest_s);
      if (!stream_->publish_end(e)) spdlog::warn("twin {}: episode {} end event not published", o_.ns, episode_id_);
    }
    spdlog::info("twin {}: episode {} finished after {} steps ({:.3f} s): {} ({}), touchdown {:.3f} m/s, tilt {:.3f} rad",
                 o_.ns, episode_id_, twin_.step_index(), twin_.time_s(), outcome, j.detail, j.touchdown_speed_mps,
                 j.tilt_error_rad);
    // Exact (hex) final state, for comparisons with in-process episodes (policy_participant_test).
    const physics::RigidBodyState& s = twin_.state();
    spdlog::info("twin {}: episode {} final state p {:a} {:a} {:a} v {:a} {:a} {:a} q {:a} {:a} {:a} {:a} w {:a} {:a} {:a}",
                 o_.ns, episode_id_, s.p_WB_W.x(), s.p_WB_W.y(), s.p_WB_W.z(), s.v_WB_W.x(), s.v_WB_W.y(),
                 s.v_WB_W.z(), s.q_WB.w(), s.q_WB.x(), s.q_WB.y(), s.q_WB.z(), s.w_WB_B.x(), s.w_WB_B.y(),
                 s.w_WB_B.z());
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
      if (c.episode_id() <= last_reset_id_) {
        reject_log_.reject("twin_control: reset to episode " + std::to_string(c.episode_id()) +
                           ", not after episode " + std::to_string(last_reset_id_));
        continue;
      }
      EpisodeSpec s;
      s.episode_id = c.episode_id();
      s.seed = c.seed();
      s.randomize = c.randomize_dynamics();
      s.max_steps = c.max_steps();
      msg::DroneState_ as_state;  // the reset state, checked as a drone state
      to_msg(body_state(c), as_state);
      as_state.rotor_speed_radps().assign(rotor_count_, 0.0);
      if (const std::string why = check(as_state, rotor_count_); !why.empty()) {
        reject_log_.reject("twin_control: reset to episode " + std::to_string(c.episode_id()) + ": " + why);
        continue;
      }
      if (!(std::abs(c.plate_angle_rad()) < M_PI / 2)) {
        reject_log_.reject("twin_control: plate angle " + std::to_string(c.plate_angle_rad()) + " rad");
        continue;
      }
      s.s0 = body_state(as_state);
      s.plate_angle_rad = c.plate_angle_rad();
      s.goal = landing_goal_fields(c);
      last_reset_id_ = c.episode_id();
      pending_reset_ = std::move(s);
    }
  }

  void drain_commands_discard() {
    RotorCommandMsg c;
    while (commands_.take(c) == TakeResult::kSample) {
    }
  }

  // Checks a command against the running episode; "" when usable. Steps in [lo, hi] accepted.
  std::string command_problem(const RotorCommandMsg& c, std::uint64_t lo, std::uint64_t hi) const {
    if (c.episode_id() != episode_id_) {
      return "rotor_command for episode " + std::to_string(c.episode_id()) + " while running episode " +
             std::to_string(episode_id_);
    }
    if (c.step() < lo || c.step() > hi) {
      return "rotor_command for step " + std::to_string(c.step()) + ", expected " +
             (lo == hi ? std::to_string(lo) : std::to_string(lo) + ".." + std::to_string(hi));
    }
    return check(c, rotor_count_);
  }

  // Lockstep: blocks until the command for step k arrives.
  // The first command of an episode (step 0) answers the handshake of start_episode(): until it
  // arrives, the goal (and in real time the start state) is written again every kHandshakeRepeat.
  // A latched sample written once, a moment before control's reader matched, sometimes never
  // reaches that late-joining reader with Fast DDS 2.9 (the reader stays matched and empty: seen
  // as "no landing goal ... within 10 s (matched writers: landing_goal 1 ...)" in control while the
  // twin waited for command 0; transient-local late-joiner delivery, cf. eProsima/Fast-DDS#3822).
  // A fresh write goes to the matched readers directly. Repeats are harmless: control and policy
  // keep the newest goal of an episode; a real-time control answers only the newest state.
  static constexpr auto kHandshakeRepeat = std::chrono::milliseconds(50);

  Wait wait_command(std::uint64_t k, RotorCommandMsg& out) {
    const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o_.lockstep_timeout_s));
    const bool handshake = k == 0;
    auto next_repeat = Clock::now() + kHandshakeRepeat;
    int repeats = 0;
    for (;;) {
      bool got = false;
      RotorCommandMsg c;
      while (commands_.take(c) == TakeResult::kSample) {
        if (got) {
          reject_log_.reject("rotor_command for step " + std::to_string(c.step()) + " after the one for step " +
                             std::to_string(k));
          continue;
        }
        if (const std::string why = command_problem(c, k, k); !why.empty()) {
          reject_log_.reject(why);
          continue;
        }
        out = c;
        got = true;
      }
      if (got) {
        if (repeats > 0) {
          spdlog::info("twin {}: first rotor_command of episode {} after {} re-sends of the goal{}", o_.ns, episode_id_,
                       repeats, o_.clock == TwinClock::kRealtime ? " and start state" : "");
        }
        return Wait::kGot;
      }
      drain_control();
      if (shutdown_.requested()) return Wait::kShutdown;
      if (pending_reset_) return Wait::kInterrupted;
      auto now = Clock::now();
      if (now >= deadline) return Wait::kTimeout;
      if (handshake && now >= next_repeat) {
        if (!goal_writer_.write(goal_msg_)) spdlog::warn("twin {}: landing goal of episode {} not re-sent", o_.ns, episode_id_);
        if (o_.clock == TwinClock::kRealtime) publish_state(msg::TWIN_MODE_REALTIME);
        ++repeats;
        next_repeat = now + kHandshakeRepeat;
      }
      now = Clock::now();
      (void)waiter_.wait(handshake ? std::min(deadline, next_repeat) - now : deadline - now);
    }
  }

  bool ended(physics::StepStatus st) const {
    return st != physics::StepStatus::kRunning || (max_steps_ != 0 && twin_.step_index() >= max_steps_);
  }

  std::string outcome_of(physics::StepStatus st) const {
    if (st == physics::StepStatus::kDiverged) return "diverged";
    if (st == physics::StepStatus::kRejectedCommand) return "rejected_command";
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
        case Wait::kInterrupted:
          finish("aborted");
          return 0;
      }
      command_ = Eigen::Map<const Eigen::VectorXd>(cmd.rotor_speed_radps().data(),
                                                   static_cast<Eigen::Index>(cmd.rotor_speed_radps().size()));
      if (commit_.committed()) command_ = commit_.idle_command();  // the perch commit: motors cut
      record_step(&cmd);
      const physics::StepStatus st = twin_.step(command_);
      commit_.after_step(twin_);
      if (ended(st)) {
        log_lockstep_timing(Clock::now() - episode_start);
        finish(outcome_of(st));
        return 0;
      }
    }
  }

  // One line the benchmark (tests/bench/dds_bench.cpp) parses: steps/s and the state → command
  // round trip (publish of state k to the arrival of command k) percentiles.
  void log_lockstep_timing(Clock::duration wall) {
    if (rtt_us_.empty()) return;
    std::vector<float> sorted = rtt_us_;
    std::sort(sorted.begin(), sorted.end());
    const auto pct = [&](double q) { return sorted[static_cast<std::size_t>(q * static_cast<double>(sorted.size() - 1))]; };
    const double seconds = std::chrono::duration<double>(wall).count();
    spdlog::info("twin {}: lockstep timing: steps={} wall_s={:.4f} steps_per_s={:.1f} rtt_p50_us={:.2f} rtt_p99_us={:.2f}",
                 o_.ns, rtt_us_.size(), seconds, static_cast<double>(rtt_us_.size()) / seconds, pct(0.50), pct(0.99));
  }

  // Real time: takes every fresh command, keeps the newest. Returns true if one was accepted.
  bool drain_commands_realtime(std::uint64_t k) {
    const auto window = static_cast<std::uint64_t>(std::ceil(o_.command_timeout_s / o_.physics.dt_s * o_.realtime_rate));
    const std::uint64_t lo = k > window ? k - window : 0;
    bool got = false;
    RotorCommandMsg c;
    while (commands_.take(c) == TakeResult::kSample) {
      if (const std::string why = command_problem(c, lo, k); !why.empty()) {
        reject_log_.reject(why);
        continue;
      }
      last_cmd_ = c;
      got = true;
    }
    if (got) {
      has_cmd_ = true;
      last_cmd_wall_ = Clock::now();
      lost_at_cmd_ = commands_.liveliness_lost();
    }
    return got;
  }

  int run_realtime() {
    using Dur = Clock::duration;
    const auto period = std::chrono::duration_cast<Dur>(std::chrono::duration<double>(o_.physics.dt_s / o_.realtime_rate));
    const auto timeout = std::chrono::duration_cast<Dur>(std::chrono::duration<double>(o_.command_timeout_s));
    has_cmd_ = false;
    bool safe = false;
    // The clock starts with the first command for this episode (control is up).
    publish_state(msg::TWIN_MODE_REALTIME);
    RotorCommandMsg first;
    switch (wait_command(0, first)) {
      case Wait::kGot:
        last_cmd_ = first;
        has_cmd_ = true;
        last_cmd_wall_ = Clock::now();
        lost_at_cmd_ = commands_.liveliness_lost();
        break;
      case Wait::kTimeout:
        spdlog::error("twin {}: no first rotor_command within {} s", o_.ns, o_.lockstep_timeout_s);
        finish("aborted");
        return 2;
      default:
        finish("aborted");
        return 0;
    }
    auto next = Clock::now();
    for (;;) {
      (void)drain_commands_realtime(twin_.step_index());
      drain_control();
      if (shutdown_.requested() || pending_reset_) {
        finish("aborted");
        return 0;
      }
      // Watchdog: command age (wall clock) and the command writer's DDS liveliness.
      const auto age = Clock::now() - last_cmd_wall_;
      // Liveliness trips only as an event: a writer lost it after the newest command arrived and
      // none is alive now. alive_writers() alone reads 0 for a while after the first commands
      // (the reader learns of AUTOMATIC liveliness after the data), which tripped the safe state
      // 3 ms into a healthy flight ("alive 0, matched 1, lost 0 times").
      const bool alive = commands_.liveliness_lost() == lost_at_cmd_ || commands_.alive_writers() > 0;
      const bool fresh = has_cmd_ && age <= timeout && alive;
      if (!safe && !fresh) {
        safe = true;
        ++summary_.safe_state_entries;
        safe_descent_.engage(twin_.state());
        spdlog::warn("twin {}: watchdog: {} → safe state (controlled descent at {} m/s holding x={:.2f}, y={:.2f})",
                     o_.ns,
                     alive ? fmt::format("newest rotor_command is {:.0f} ms old (limit {:.0f} ms)",
                                         std::chrono::duration<double, std::milli>(age).count(), o_.command_timeout_s * 1e3)
                           : fmt::format("rotor_command writer lost DDS liveliness (alive {}, matched {}, lost {} times)",
                                         commands_.alive_writers(), commands_.matched_writers(),
                                         commands_.liveliness_lost()),
                     o_.safe_descent_mps, safe_descent_.hold_xy_W().x(), safe_descent_.hold_xy_W().y());
      } else if (safe && fresh) {
        safe = false;
        spdlog::info("twin {}: fresh rotor_command (step {}): resumed", o_.ns, last_cmd_.step());
      }
      const RotorCommandMsg* applied = nullptr;
      if (safe) {
        // The descent law of control/safe_descent.h (it also says why it must right a tumbled drone).
        command_ = safe_descent_.update(twin_.state(), o_.physics.dt_s).rotor_speed_radps;
      } else {
        command_ = Eigen::Map<const Eigen::VectorXd>(last_cmd_.rotor_speed_radps().data(),
                                                     static_cast<Eigen::Index>(last_cmd_.rotor_speed_radps().size()));
        applied = &last_cmd_;
      }
      if (commit_.committed()) command_ = commit_.idle_command();  // the perch commit: motors cut
      record_step(applied);
      const physics::StepStatus st = twin_.step(command_);
      commit_.after_step(twin_);
      publish_state(safe ? msg::TWIN_MODE_SAFE : msg::TWIN_MODE_REALTIME);
      if (ended(st)) {
        finish(outcome_of(st));
        return 0;
      }
      // Pace with the wall clock; wake-ups on commands in between only store them.
      next += period;
      const auto now = Clock::now();
      if (now > next + 50 * period) {
        spdlog::warn("twin {}: {:.1f} ms behind the wall clock; skipping ahead", o_.ns,
                     std::chrono::duration<double, std::milli>(now - next).count());
        next = now;
      }
      while (Clock::now() < next && !shutdown_.requested()) {
        (void)waiter_.wait(next - Clock::now());
        (void)drain_commands_realtime(twin_.step_index());
        drain_control();
        if (pending_reset_) break;
      }
    }
  }

  TwinParticipantOptions o_;
  ShutdownSignal& shutdown_;
  physics::Twin twin_;
  control::SafeDescent safe_descent_;  // realtime watchdog: the safe state
  training::PerchCommit commit_;  // task episodes: the landing task's perch commit (inactive otherwise)
  DdsParticipant dds_;
  DdsWriter<msg::DroneState_PubSubType> state_writer_;
  DdsWriter<msg::LandingGoal_PubSubType> goal_writer_;
  DdsReader<msg::RotorCommand_PubSubType> commands_;
  DdsReader<msg::TwinControl_PubSubType> control_;
  std::optional<EpisodeStreamWriter> stream_;
  DdsWaiter waiter_;
  RejectLog reject_log_;

  std::size_t rotor_count_ = 0;
  std::uint64_t episode_id_ = 0;
  std::uint64_t max_steps_ = 0;
  std::uint64_t last_reset_id_ = 0;
  std::optional<EpisodeSpec> pending_reset_;
  Eigen::VectorXd command_;
  DroneStateMsg state_msg_;
  EpisodeStepMsg step_msg_;
  TwinEpisodeSummary summary_;
  std::vector<float> rtt_us_;  // lockstep: state k out → command k in, µs, per step
  msg::LandingGoal_ goal_msg_;  // the running episode's goal, as published (re-sent in the handshake)
  // Real time: newest accepted command and when it arrived.
  RotorCommandMsg last_cmd_;
  bool has_cmd_ = false;
  Clock::time_point last_cmd_wall_{};
  std::uint64_t lost_at_cmd_ = 0;  // commands_.liveliness_lost() when the newest command arrived
};

}  // namespace

int run_twin_participant(const TwinParticipantOptions& options, ShutdownSignal& shutdown,
                         std::vector<TwinEpisodeSummary>* summaries) {
  options.validate();
  TwinRunner runner(options, shutdown);
  const int rc = runner.run(summaries);
  runner.flush_stream();
  return rc;
}

}  // namespace perch::twin
