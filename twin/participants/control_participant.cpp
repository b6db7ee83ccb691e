#include "twin/participants/control_participant.h"

#include <chrono>
#include <cmath>
#include <deque>
#include <map>
#include <optional>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "control/geometric_controller.h"
#include "control/step_response.h"
#include "perch_msgs/DroneStatePubSubTypes.h"
#include "perch_msgs/LandingGoalPubSubTypes.h"
#include "perch_msgs/PositionSetpointPubSubTypes.h"
#include "perch_msgs/RotorCommandPubSubTypes.h"
#include "physics/airframe.h"
#include "twin/dds/dds_convert.h"
#include "twin/dds/dds_endpoint.h"
#include "twin/dds/dds_names.h"
#include "twin/dds/dds_waiter.h"
#include "twin/participants/setpoint_guard.h"
#include "twin/participants/state_answering.h"

namespace perch::twin {

namespace msg = perch_msgs::msg::dds_;
using Clock = std::chrono::steady_clock;

void ControlParticipantOptions::validate() const {
  const auto bad = [](const std::string& what) { throw std::invalid_argument("control: " + what); };
  validate_namespace(ns);
  validate_domain_id(domain_id);
  if (policy_period_steps < 1) bad("policy period must be >= 1 step, got " + std::to_string(policy_period_steps));
  if (!(dt_s > 0)) bad("dt must be > 0 s, got " + std::to_string(dt_s));
  if (!goal_offset_W.allFinite()) bad("goal offset must be finite");
  if (!(wait_timeout_s > 0)) bad("wait timeout must be > 0 s, got " + std::to_string(wait_timeout_s));
  if (!(setpoint_timeout_s > 0)) bad("setpoint timeout must be > 0 s, got " + std::to_string(setpoint_timeout_s));
  if (!(brake_after_s > 0)) bad("brake-after must be > 0 s, got " + std::to_string(brake_after_s));
  if (max_tilt_rad && !(*max_tilt_rad > 0 && *max_tilt_rad < M_PI / 2))
    bad("max tilt must be in (0, pi/2) rad, got " + std::to_string(*max_tilt_rad));
}

namespace {

// Brakes logged per episode: a loaded machine can brake often, and only the first few are logged.
constexpr int kLoggedBrakes = 3;

// The airframe's gains, with the tilt limit if one is given (--max-tilt, or the task's:
// training::task_controller_params).
control::GeometricControllerParams controller_params(const ControlParticipantOptions& o) {
  control::GeometricControllerParams p = control::load_controller_params_by_name(o.airframe);
  if (o.max_tilt_rad) {
    p.max_tilt_rad = *o.max_tilt_rad;
    p.validate("control participant controller");
  }
  return p;
}

class ControlRunner {
 public:
  ControlRunner(const ControlParticipantOptions& o, ShutdownSignal& shutdown)
      : o_(o),
        shutdown_(shutdown),
        airframe_(physics::load_airframe_by_name(o.airframe)),
        controller_(airframe_, controller_params(o)),
        dds_(disabled_until_enable({o.domain_id, "perch_control_" + o.ns, "control"})),
        states_(dds_, set_topic(o.ns, kDroneStateTopic), "flight_reader"),
        goals_(dds_, set_topic(o.ns, kLandingGoalTopic), "latched_reader"),
        setpoints_(dds_, set_topic(o.ns, kPositionSetpointTopic), "flight_reader"),
        commands_(dds_, set_topic(o.ns, kRotorCommandTopic), "flight_writer"),
        reject_log_("control " + o.ns),
        guard_({o.dt_s, o.brake_after_s, o.setpoint_timeout_s}) {
    waiter_.attach(states_.data_condition());
    waiter_.attach(goals_.data_condition());
    waiter_.attach(setpoints_.data_condition());
    waiter_.attach(shutdown_.condition());
    dds_.enable();  // every endpoint exists (DdsParticipantOptions::enabled)
  }

  int run() {
    spdlog::info("control {}: up ({} setpoints, {})", o_.ns, o_.source == SetpointSource::kGoal ? "goal" : "policy",
                 o_.lockstep ? "lockstep" : "real time");
    return answer_states(
        waiter_, pending_, o_.lockstep, shutdown_, [&] { drain(); }, [&](const DroneStateMsg& s) { return answer(s); },
        [&](const DroneStateMsg& s) { resend(s); });
  }

 private:
  // Takes everything waiting: states are queued, goals and setpoints stored by episode/step.
  void drain() {
    DroneStateMsg s;
    while (states_.take(s) == TakeResult::kSample) {
      if (const std::string why = check(s, airframe_.rotors.size()); !why.empty()) {
        reject_log_.reject("drone_state step " + std::to_string(s.step()) + ": " + why);
        continue;
      }
      pending_.push_back(s);
    }
    msg::LandingGoal_ g;
    while (goals_.take(g) == TakeResult::kSample) {
      if (const std::string why = check(g); !why.empty()) {
        reject_log_.reject("landing_goal of episode " + std::to_string(g.episode_id()) + ": " + why);
        continue;
      }
      goal_ = g;
    }
    PositionSetpointMsg sp;
    while (setpoints_.take(sp) == TakeResult::kSample) {
      if (const std::string why = check(sp); !why.empty()) {
        reject_log_.reject("position_setpoint step " + std::to_string(sp.step()) + ": " + why);
        continue;
      }
      if (sp.episode_id() == episode_id_ && sp == setpoint_msg_) continue;  // a re-send of the one in use
      if (sp.episode_id() < episode_id_ || (sp.episode_id() == episode_id_ && sp.step() < next_tick_)) {
        reject_log_.reject("position_setpoint for episode " + std::to_string(sp.episode_id()) + " step " +
                           std::to_string(sp.step()) + " is stale (at episode " + std::to_string(episode_id_) +
                           ", next tick " + std::to_string(next_tick_) + ")");
        continue;
      }
      setpoints_by_step_[{sp.episode_id(), sp.step()}] = sp;
    }
  }

  // Blocks (WaitSet) until `ready` holds, draining as samples arrive. False on timeout/shutdown.
  template <class Ready>
  bool wait_until(Ready ready, const char* what, std::uint64_t step) {
    const WaitOutcome w = waiter_.wait_until(
        ready, [&] { drain(); }, deadline_in(o_.wait_timeout_s), shutdown_);
    if (w == WaitOutcome::kTimeout) {
      spdlog::error(
          "control {}: no {} for episode {} step {} within {} s (matched writers: landing_goal {}, "
          "position_setpoint {}; drone_state {})",
          o_.ns, what, episode_id_, step, o_.wait_timeout_s, goals_.matched_writers(), setpoints_.matched_writers(),
          states_.matched_writers());
    }
    return w == WaitOutcome::kReady;
  }

  int answer(const DroneStateMsg& s) {
    const std::uint64_t k = s.step();
    const EpisodeChange change = follow_episode(s, followed_, o_.lockstep, reject_log_);
    episode_id_ = followed_.id;
    if (change == EpisodeChange::kOld) return 0;
    if (change == EpisodeChange::kNew) {
      // A new episode (or a restarted twin's new run of it): fresh controller state, its goal, no
      // setpoint held yet; setpoints of older episodes, and a previous run's beyond this step, go.
      controller_.reset();
      has_setpoint_ = false;
      guard_.reset();
      brakes_ = 0;
      start_hold_.reset();
      // Real time, joining an episode mid-flight: the twin's clock starts with the first command,
      // so another control flew steps 0..k−1 and is gone (this one was restarted after it died).
      // The policy's setpoints would act from wherever the twin's safe descent left the drone:
      // hold where it is. (Not the state's twin_mode: the first state answered can be one of the
      // drone_state writer's transient-local history, from before the safe state.)
      if (!o_.lockstep && o_.source == SetpointSource::kPolicy && k > 0) {
        guard_.hold_now(position(s), "joined episode " + std::to_string(episode_id_) + " at step " + std::to_string(k) +
                                         ", mid-flight");
        const Eigen::Vector3d& p = guard_.rest_position_W();
        spdlog::warn("control {}: {}: holding position ({:.2f}, {:.2f}, {:.2f}) for the rest of the episode", o_.ns,
                     guard_.reason(), p.x(), p.y(), p.z());
      }
      next_tick_ = 0;
      setpoints_by_step_.erase(setpoints_by_step_.begin(), setpoints_by_step_.lower_bound({episode_id_, 0}));
      setpoints_by_step_.erase(setpoints_by_step_.upper_bound({episode_id_, k}),
                               setpoints_by_step_.lower_bound({episode_id_ + 1, 0}));
    }
    if (o_.source == SetpointSource::kGoal) {
      const bool ok = wait_until([&] { return goal_ && goal_->episode_id() == episode_id_; }, "landing goal", k);
      if (!ok) return shutdown_.requested() ? 0 : 2;
      setpoint_.p_des_W = Eigen::Vector3d(goal_->p_W()[0], goal_->p_W()[1], goal_->p_W()[2]) + o_.goal_offset_W;
      setpoint_.v_des_W = Eigen::Vector3d(goal_->v_W()[0], goal_->v_W()[1], goal_->v_W()[2]);
      setpoint_step_ = 0;
      has_setpoint_ = true;
    } else if (k % static_cast<std::uint64_t>(o_.policy_period_steps) == 0 || !o_.lockstep) {
      // Policy tick: the setpoint of this very step (lockstep); in real time, at every step, the
      // newest one that has arrived (a setpoint late for its tick is used as soon as it is here).
      const auto key = std::make_pair(episode_id_, k);
      if (o_.lockstep) {
        const bool ok = wait_until([&] { return setpoints_by_step_.count(key) != 0; }, "position setpoint", k);
        if (!ok) return shutdown_.requested() ? 0 : 2;
      }
      auto it = o_.lockstep ? setpoints_by_step_.find(key) : latest_setpoint(k);
      if (it != setpoints_by_step_.end()) {
        setpoint_msg_ = it->second;
        setpoint_ = setpoint(it->second);
        setpoint_step_ = it->second.step();
        if (!has_setpoint_ && !o_.lockstep) {
          spdlog::info("control {}: episode {}: flying the policy's setpoints from step {}", o_.ns, episode_id_, k);
        }
        has_setpoint_ = true;
        next_tick_ = it->second.step() + 1;  // lockstep: k + 1
        setpoints_by_step_.erase(setpoints_by_step_.begin(), std::next(it));
      }
    }
    if (!o_.lockstep && o_.source == SetpointSource::kPolicy && has_setpoint_) guard(s, k);
    const bool policy =
        o_.source == SetpointSource::kPolicy && has_setpoint_ && guard_.mode() == SetpointGuard::Mode::kFollow;
    const bool guarded = o_.source == SetpointSource::kPolicy && has_setpoint_ && !policy;
    control::PositionSetpoint flown = setpoint_;
    if (guarded) flown = rest_at(guard_.rest_position_W(), setpoint_.yaw_des);
    RotorCommandMsg& c = command_msg_;
    c.episode_id(episode_id_);
    c.step(k);
    if (has_setpoint_) {
      const control::ControlOutput out = controller_.update(body_state(s), flown, o_.dt_s);
      c.rotor_speed_radps().assign(out.rotor_speed_radps.data(),
                                   out.rotor_speed_radps.data() + out.rotor_speed_radps.size());
      c.controller_ok(out.status == control::ControllerStatus::kOk ||
                      out.status == control::ControllerStatus::kSaturated);
    } else {
      // Real time with a policy that has not spoken yet: hold the position of the episode's first
      // state seen, closed loop. (Open-loop hover thrust, as before, drifted: a policy stalled
      // before its first setpoint let the drone fly out of bounds in the kill campaign.)
      if (!start_hold_) {
        start_hold_ = rest_at(position(s), control::yaw_of(body_state(s).q_WB));
      }
      flown = *start_hold_;
      const control::ControlOutput out = controller_.update(body_state(s), flown, o_.dt_s);
      c.rotor_speed_radps().assign(out.rotor_speed_radps.data(),
                                   out.rotor_speed_radps.data() + out.rotor_speed_radps.size());
      c.controller_ok(false);  // not the policy's command
    }
    c.setpoint_step(setpoint_step_);
    c.p_des_W({flown.p_des_W.x(), flown.p_des_W.y(), flown.p_des_W.z()});
    c.v_des_W({flown.v_des_W.x(), flown.v_des_W.y(), flown.v_des_W.z()});
    c.has_action(policy);
    c.action(policy ? setpoint_msg_.action() : std::array<double, 2>{0.0, 0.0});
    if (!commands_.write(c)) spdlog::warn("control {}: rotor_command of step {} not published", o_.ns, k);
    return 0;
  }

  // Real time, policy setpoints: follow, brake or hold (setpoint_guard.h), logged as it changes.
  void guard(const DroneStateMsg& s, std::uint64_t k) {
    const bool twin_safe = s.twin_mode() == msg::TWIN_MODE_SAFE;
    switch (guard_.update(k, setpoint_step_, twin_safe, position(s))) {
      case SetpointGuard::Change::kNone: break;
      case SetpointGuard::Change::kBrakeStarted:
        ++brakes_;
        if (brakes_ <= kLoggedBrakes) {
          spdlog::warn("control {}: episode {}: no policy setpoint for {:.0f} ms (last for step {}): braking{}", o_.ns,
                       episode_id_, o_.brake_after_s * 1e3, setpoint_step_,
                       brakes_ == kLoggedBrakes ? " (further brakes of this episode not logged)" : "");
        }
        break;
      case SetpointGuard::Change::kBrakeEnded:
        if (brakes_ <= kLoggedBrakes) {
          spdlog::info("control {}: episode {}: policy setpoints again (one {:.0f} ms late): following", o_.ns,
                       episode_id_, guard_.last_brake_age_s() * 1e3);
        }
        break;
      case SetpointGuard::Change::kHeld: {
        const Eigen::Vector3d& p = guard_.rest_position_W();
        spdlog::warn(
            "control {}: {} (last setpoint for step {}): holding position ({:.2f}, {:.2f}, {:.2f}) for the rest "
            "of the episode",
            o_.ns, guard_.reason(), setpoint_step_, p.x(), p.y(), p.z());
        break;
      }
    }
  }

  static Eigen::Vector3d position(const DroneStateMsg& s) {
    return Eigen::Vector3d(s.p_WB_W()[0], s.p_WB_W()[1], s.p_WB_W()[2]);
  }

  // At rest at p_W, heading `yaw`: what the start hold, the brake and the hold fly.
  static control::PositionSetpoint rest_at(const Eigen::Vector3d& p_W, double yaw) {
    control::PositionSetpoint hold;
    hold.p_des_W = p_W;
    hold.yaw_des = yaw;
    return hold;
  }

  // The twin re-sent the state answered last (its handshake): the same command once more.
  void resend(const DroneStateMsg& s) {
    if (command_msg_.episode_id() != s.episode_id() || command_msg_.step() != s.step()) return;  // not answered
    if (!commands_.write(command_msg_))
      spdlog::warn("control {}: rotor_command of step {} not re-sent", o_.ns, command_msg_.step());
  }

  std::map<std::pair<std::uint64_t, std::uint64_t>, PositionSetpointMsg>::iterator latest_setpoint(std::uint64_t k) {
    auto it = setpoints_by_step_.upper_bound({episode_id_, k});
    if (it == setpoints_by_step_.begin()) return setpoints_by_step_.end();
    --it;
    return it->first.first == episode_id_ ? it : setpoints_by_step_.end();
  }

  ControlParticipantOptions o_;
  ShutdownSignal& shutdown_;
  physics::Airframe airframe_;
  control::GeometricController controller_;
  DdsParticipant dds_;
  DdsReader<msg::DroneState_PubSubType> states_;
  DdsReader<msg::LandingGoal_PubSubType> goals_;
  DdsReader<msg::PositionSetpoint_PubSubType> setpoints_;
  DdsWriter<msg::RotorCommand_PubSubType> commands_;
  DdsWaiter waiter_;
  RejectLog reject_log_;

  std::deque<DroneStateMsg> pending_;
  std::optional<msg::LandingGoal_> goal_;
  std::map<std::pair<std::uint64_t, std::uint64_t>, PositionSetpointMsg> setpoints_by_step_;
  FollowedEpisode followed_;  // the episode (and its newest step) the states belong to
  std::uint64_t episode_id_ = 0;
  std::uint64_t next_tick_ = 0;
  bool has_setpoint_ = false;
  control::PositionSetpoint setpoint_;
  PositionSetpointMsg setpoint_msg_;
  std::uint64_t setpoint_step_ = 0;
  SetpointGuard guard_;                                  // real time: follow, brake or hold
  int brakes_ = 0;                                       // brakes this episode
  std::optional<control::PositionSetpoint> start_hold_;  // real time: before the policy's first setpoint
  RotorCommandMsg command_msg_;
};

}  // namespace

int run_control_participant(const ControlParticipantOptions& options, ShutdownSignal& shutdown) {
  options.validate();
  ControlRunner runner(options, shutdown);
  return runner.run();
}

}  // namespace perch::twin
