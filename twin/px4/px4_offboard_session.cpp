#include "twin/px4/px4_offboard_session.h"

#include <cmath>

#include "control/step_response.h"

#include "training/landing_goal.h"
#include "twin/px4/px4_frames.h"

namespace perch::twin::px4 {

namespace {

control::PositionSetpoint hold_at(const physics::RigidBodyState& s, double yaw) {
  control::PositionSetpoint sp;
  sp.p_des_W = s.p_WB_W;
  sp.yaw_des = yaw;
  return sp;
}

}  // namespace

const char* to_string(SessionPhase phase) {
  switch (phase) {
    case SessionPhase::kIdle: return "idle";
    case SessionPhase::kAligning: return "aligning";
    case SessionPhase::kEpisode: return "episode";
    case SessionPhase::kCommitted: return "committed";
  }
  return "unknown";
}

OffboardSession::OffboardSession(const OffboardSessionOptions& options)
    : o_(options), next_episode_id_(options.first_episode_id) {}

SessionEvents OffboardSession::end_episode(const std::string& why) {
  SessionEvents e;
  if (phase_ == SessionPhase::kEpisode || phase_ == SessionPhase::kCommitted) e.ended = why;
  phase_ = SessionPhase::kIdle;
  hold_.reset();
  policy_setpoint_.reset();
  return e;
}

SessionEvents OffboardSession::on_status(double t, bool armed, std::uint8_t nav_state, std::uint8_t user_intention) {
  armed_ = armed;
  offboard_ = nav_state == static_cast<std::uint8_t>(NavState::kOffboard);
  const bool intention_offboard = user_intention == static_cast<std::uint8_t>(NavState::kOffboard);
  // Only the pilot's switch INTO offboard engages: PX4 also returns to OFFBOARD by itself after its
  // offboard-loss fallback (the intention stayed OFFBOARD), and a bridge started during such a
  // fallback must not take over either.
  const bool engaged_now = intention_offboard && status_seen_ && !intention_offboard_;
  if (!status_seen_ && intention_offboard) waiting_for_pilot_ = true;
  status_seen_ = true;
  intention_offboard_ = intention_offboard;
  if (waiting_for_pilot_ && (!armed_ || !intention_offboard)) {
    waiting_for_pilot_ = false;  // the pilot took over (or the vehicle is down): the next engagement is theirs
  }
  if (phase_ != SessionPhase::kIdle && !armed_) {
    return end_episode(phase_ == SessionPhase::kCommitted ? "PX4 disarmed (the perch commit)" : "PX4 disarmed");
  }
  if (phase_ != SessionPhase::kIdle && !offboard_) {
    if (intention_offboard) waiting_for_pilot_ = true;  // a failsafe, not the pilot: PX4 would come back
    return end_episode("PX4 left OFFBOARD (nav_state " + std::to_string(nav_state) + ")");
  }
  if (phase_ == SessionPhase::kIdle && engaged_now && offboard_ && armed_ && last_state_ && !waiting_for_pilot_) {
    phase_ = SessionPhase::kAligning;
    align_started_t_ = t;
    hold_ = hold_at(*last_state_, o_.heading_W_rad);
    touched_ = false;
  }
  return {};
}

SessionEvents OffboardSession::on_heartbeat_stopped(double /*t*/, const std::string& why) {
  if (phase_ == SessionPhase::kIdle) return {};
  if (phase_ == SessionPhase::kCommitted) return {};  // expected: the disarm ends it
  waiting_for_pilot_ = true;
  return end_episode("offboard heartbeat stopped (" + why + "); waiting for the pilot to take over");
}

void OffboardSession::on_land_detected(bool contact) { touched_ = touched_ || contact; }

SessionEvents OffboardSession::on_odometry(double t, double sample_s, const physics::RigidBodyState& s) {
  last_state_ = s;
  last_odometry_t_ = t;
  SessionEvents e;
  if (phase_ == SessionPhase::kAligning) {
    const double yaw_error = std::abs(wrap_pi(control::yaw_of(s.q_WB) - o_.heading_W_rad));
    const bool aligned = yaw_error < o_.align_yaw_tolerance_rad && s.w_WB_B.norm() < o_.align_rate_tolerance_radps &&
                         s.v_WB_W.norm() < o_.align_speed_tolerance_mps;
    const bool late = t - align_started_t_ > o_.align_timeout_s;
    if (aligned || late) {
      if (!aligned) {
        e.note = "heading not aligned after " + std::to_string(o_.align_timeout_s) + " s (yaw error " +
                 std::to_string(yaw_error) + " rad): the episode starts anyway";
      }
      phase_ = SessionPhase::kEpisode;
      episode_id_ = next_episode_id_++;
      t0_sample_s_ = sample_s;
      episode_started_t_ = t;
      e.episode_started = true;
    }
    return e;
  }
  if (phase_ == SessionPhase::kEpisode && o_.commit_at_goal && o_.goal && !touched_ &&
      training::sparse_reward(training::achieved_goal(s), *o_.goal, o_.tolerance) > 0.5) {
    phase_ = SessionPhase::kCommitted;
    policy_setpoint_.reset();
    e.commit = true;
  }
  return e;
}

void OffboardSession::on_setpoint(double t, const control::PositionSetpoint& setpoint) {
  if (phase_ != SessionPhase::kEpisode) return;
  policy_setpoint_ = setpoint;
  policy_setpoint_t_ = t;
}

std::string OffboardSession::heartbeat_blocker(double t, bool policy_present, bool setpoint_writer_lost) const {
  if (!last_odometry_t_) return "no odometry yet";
  if (t - *last_odometry_t_ > o_.odometry_timeout_s) {
    return "newest odometry is " + std::to_string(t - *last_odometry_t_) + " s old (timeout " +
           std::to_string(o_.odometry_timeout_s) + " s)";
  }
  if (waiting_for_pilot_) return "stopped in the last episode; waiting for the pilot to take over (or a disarm)";
  if (phase_ == SessionPhase::kIdle || phase_ == SessionPhase::kAligning) {
    return policy_present ? "" : "no policy participant (no live position_setpoint writer)";
  }
  if (phase_ == SessionPhase::kCommitted) return "the perch commit (forced disarm)";
  if (t - episode_started_t_ > o_.episode_time_limit_s) {
    return "the episode's time limit (" + std::to_string(o_.episode_time_limit_s) + " s)";
  }
  // Episode: the policy's setpoints must be fresh; the first one gets the timeout from the start.
  const double since = policy_setpoint_ ? t - policy_setpoint_t_ : t - episode_started_t_;
  if (since > o_.setpoint_timeout_s) {
    return policy_setpoint_ ? "newest position setpoint is " + std::to_string(since) + " s old (timeout " +
                                  std::to_string(o_.setpoint_timeout_s) + " s)"
                            : "no position setpoint " + std::to_string(since) + " s into the episode";
  }
  if (setpoint_writer_lost) return "the setpoint writer lost DDS liveliness";
  return "";
}

std::optional<control::PositionSetpoint> OffboardSession::trajectory_setpoint() const {
  switch (phase_) {
    case SessionPhase::kIdle:
      if (!last_state_) return std::nullopt;
      return hold_at(*last_state_, control::yaw_of(last_state_->q_WB));
    case SessionPhase::kAligning: return hold_;
    case SessionPhase::kEpisode:
      if (policy_setpoint_) return policy_setpoint_;
      return hold_;
    case SessionPhase::kCommitted: return hold_;  // not sent: the heartbeat is stopped
  }
  return std::nullopt;
}

}  // namespace perch::twin::px4
