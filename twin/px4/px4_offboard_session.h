#pragma once
// The bridge's offboard session (docs/px4.md, "Episodes over PX4"), without DDS: from PX4's
// vehicle status and odometry and the policy's setpoints it decides what the bridge sends to PX4
// (the heartbeat, the trajectory setpoint) and when a perch episode runs.
//
//   idle       PX4 is not in OFFBOARD (or not armed). The bridge streams the heartbeat (while a
//              policy participant is present and odometry is fresh) with a hold setpoint at the
//              vehicle's current position and heading, so PX4 may be switched to offboard at any
//              time and then holds where it is (PX4's advice: stream before switching).
//   aligning   OFFBOARD engaged: hold the position where it engaged and turn to the heading the
//              policy was trained at (yaw 0 in perch's world) until the heading is within
//              tolerance and the vehicle is still (or align_timeout_s passed: logged).
//   episode    the episode clock starts at that odometry sample (time 0, step 0): the policy's
//              setpoints are forwarded; perch states are published. With a goal and commit on,
//              the first odometry sample in flight within the landing contract's goal tolerance
//              commits: the bridge force-disarms PX4 (the perch commit: motors cut).
//   committed  after the commit: no heartbeat and no policy setpoint any more (the bridge re-sends
//              the disarm until PX4 reports it); PX4's disarm ends the episode.
// Leaving OFFBOARD (the pilot, a failsafe), a disarm or the task's time limit ends the episode;
// the next engagement starts the next episode id. After the bridge had to stop the heartbeat in
// an episode (stale setpoints, a dead policy, the time limit), it stays stopped until the pilot
// takes over (PX4's user intention is no longer OFFBOARD) or PX4 disarms: PX4 returns to OFFBOARD
// by itself when the signal comes back, and only the pilot may start the next episode.

#include <cstdint>
#include <optional>
#include <string>

#include "control/geometric_controller.h"
#include "physics/rigid_body_state.h"
#include "training/landing_goal.h"
#include "twin/px4/px4_commander.h"

namespace perch::twin::px4 {

struct OffboardSessionOptions {
  double setpoint_timeout_s = 0.5;  ///< episode: older policy setpoints stop the heartbeat, s
  double odometry_timeout_s = 0.5;  ///< older odometry stops the heartbeat, s
  double heading_W_rad = 0.0;       ///< the heading the policy was trained at, rad (perch's scene: 0)
  double align_yaw_tolerance_rad = 0.05;
  double align_rate_tolerance_radps = 0.3;
  double align_speed_tolerance_mps = 0.3;
  double align_timeout_s = 8.0;  ///< start the episode anyway after this, s
  /// The episode ends this long after its start (the task's episode_time_s: the policy's clock
  /// feature was trained on [0, 1]); the heartbeat then stops and PX4 holds in Position mode.
  double episode_time_limit_s = 6.0;
  std::uint64_t first_episode_id = 1;
  std::optional<training::Goal> goal;  ///< the landing goal (perch's convention), for the commit
  training::GoalTolerance tolerance;   ///< the landing contract's
  bool commit_at_goal = true;          ///< force-disarm at the goal (needs `goal`)
};

enum class SessionPhase { kIdle, kAligning, kEpisode, kCommitted };
[[nodiscard]] const char* to_string(SessionPhase phase);

/// What one odometry sample changed.
struct SessionEvents {
  bool episode_started = false;  ///< this sample is the episode's time 0
  bool commit = false;           ///< force-disarm PX4 now
  std::string ended;             ///< "" or why the episode ended
  std::string note;              ///< "" or something to log (alignment timed out)
};

class OffboardSession {
 public:
  explicit OffboardSession(const OffboardSessionOptions& options);

  /// vehicle_status at time t (the bridge's clock, s): arming, the running mode and the user's
  /// intention (nav_state_user_intention).
  SessionEvents on_status(double t, bool armed, std::uint8_t nav_state, std::uint8_t user_intention);
  /// The bridge stopped the heartbeat at t because of `why` (heartbeat_blocker's reason). In an
  /// episode this ends it and latches the stop until the pilot takes over or PX4 disarms.
  SessionEvents on_heartbeat_stopped(double t, const std::string& why);
  /// vehicle_land_detected: any contact latches "touched" for the episode (no commit after it).
  void on_land_detected(bool ground_contact_or_landed);
  /// An odometry sample in W at the bridge's time t, sampled at `sample_s` (PX4's clock, s).
  SessionEvents on_odometry(double t, double sample_s, const physics::RigidBodyState& state);
  /// A policy setpoint at t; counted only in an episode.
  void on_setpoint(double t, const control::PositionSetpoint& setpoint);

  /// Why the heartbeat must not flow now ("" when it may). `policy_present`: a live setpoint
  /// writer is matched; `setpoint_writer_lost`: its liveliness was lost since the newest setpoint.
  [[nodiscard]] std::string heartbeat_blocker(double t, bool policy_present, bool setpoint_writer_lost) const;
  /// The setpoint to send PX4 now, in W (none before the first odometry).
  [[nodiscard]] std::optional<control::PositionSetpoint> trajectory_setpoint() const;

  [[nodiscard]] SessionPhase phase() const { return phase_; }
  [[nodiscard]] std::uint64_t episode_id() const { return episode_id_; }
  /// Episode time of an odometry sample, s (valid in an episode).
  [[nodiscard]] double episode_time_s(double sample_s) const { return sample_s - t0_sample_s_; }
  [[nodiscard]] bool offboard() const { return offboard_; }
  [[nodiscard]] bool armed() const { return armed_; }
  /// True while the stop latch holds (see the header comment).
  [[nodiscard]] bool waiting_for_pilot() const { return waiting_for_pilot_; }

 private:
  SessionEvents end_episode(const std::string& why);

  OffboardSessionOptions o_;
  SessionPhase phase_ = SessionPhase::kIdle;
  bool armed_ = false;
  bool offboard_ = false;
  bool touched_ = false;
  bool waiting_for_pilot_ = false;
  bool intention_offboard_ = false;  // the user's intention at the last status
  bool status_seen_ = false;
  std::uint64_t episode_id_ = 0;  // of the running or last episode
  std::uint64_t next_episode_id_;
  std::optional<physics::RigidBodyState> last_state_;
  std::optional<double> last_odometry_t_;
  std::optional<control::PositionSetpoint> hold_;  // aligning: where offboard engaged
  double align_started_t_ = 0.0;
  double t0_sample_s_ = 0.0;
  double episode_started_t_ = 0.0;
  std::optional<control::PositionSetpoint> policy_setpoint_;
  double policy_setpoint_t_ = 0.0;
};

}  // namespace perch::twin::px4
