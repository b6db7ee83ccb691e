#pragma once
// The twin participant (`perch twin`, design.md §6): the Bullet twin of physics/twin.h behind DDS.
// It publishes the drone state on rt/<ns>/perch/drone_state, applies rotor commands from
// rt/<ns>/perch/rotor_command, takes resets from rt/<ns>/perch/twin_control, publishes each
// episode's goal, and streams every step and the episode events to trainers (episode_stream.h).
//
// Two clocks:
//   lockstep  — state k out, then block (WaitSet) until the command for exactly step k arrives,
//               then step. Commands of another step or episode are rejected with a logged reason.
//   realtime  — step with the wall clock (scaled by realtime_rate), replaying the newest command.
//               A watchdog on command age and on the command writer's DDS liveliness switches to
//               a safe state: a controlled descent at safe_descent_mps holding the horizontal
//               position where it tripped (control/safe_descent.h: the twin's own geometric
//               controller, righting a drone the held command tumbled), motors to idle after
//               touchdown. A fresh command ends the safe state ("resumed"). Before it trips, a
//               command older than hold_after_s is not replayed: the twin holds position itself.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "physics/twin.h"
#include "training/training_config.h"

namespace perch::twin {

class ShutdownSignal;

enum class TwinClock { kLockstep, kRealtime };

struct TwinParticipantOptions {
  std::string ns = "twin0";       ///< namespace of this twin set (rt/<ns>/perch/...)
  int domain_id = 0;              ///< DDS domain, 0..232
  std::string airframe = "x500";  ///< physics/airframes/<name>.toml
  double plate_angle_rad = 0.0;   ///< incline of the camera's top plate, rad, |.| < π/2
  physics::TwinOptions physics;   ///< physics step (default 2 ms), judge, time limit
  TwinClock clock = TwinClock::kLockstep;

  /// Self-driven episodes: the twin resets itself `episodes` times (ids 1..N, seeds seed+i).
  /// 0: wait for TwinControl resets only.
  int episodes = 1;
  std::uint64_t seed = 1;                       ///< seed of episode 1 (dynamics randomization draw)
  bool randomize_dynamics = false;              ///< draw μ from physics::RandomizationRanges defaults
  Eigen::Vector3d start_p_WB_W{0.0, 0.0, 2.5};  ///< self-driven start position (at rest, level), m

  /// Before each self-driven episode, wait until this many readers have matched drone_state
  /// (the control participant, plus a policy when one is in the set), s.
  int expected_readers = 1;
  /// ... and until this many trainers have matched the episode stream (0: do not wait).
  int expected_trainers = 0;
  double discovery_timeout_s = 15.0;  ///< give up (exit code 3) if they do not appear, s
  double lockstep_timeout_s = 10.0;   ///< lockstep: abort the episode if command k takes longer, s

  double realtime_rate = 1.0;      ///< realtime: simulated seconds per wall second, (0, 100]
  double command_timeout_s = 0.1;  ///< realtime watchdog: newest command older than this, s
  double safe_descent_mps = 0.5;   ///< realtime safe state: descent speed, m/s
  /// realtime: a command older than this is not replayed (the hold), s, > 0 and more than two wall
  /// periods (2 dt / rate); >= command_timeout_s: no hold
  double hold_after_s = 0.02;

  bool stream_episodes = true;  ///< publish EpisodeStep_/EpisodeEvent_ for trainers
  /// Before each self-driven episode, wait until a trainer's TrainerDemand_ asks for data
  /// (idl/TrainerDemand.idl): sets fly no faster than the trainer learns, at its schedule's ratio
  /// of policy steps to updates (issue 18).
  bool await_demand = false;

  /// Fly the landing task of a training config (`perch twin --task-config`,
  /// training/landing_rules.h): self-driven episode i starts as run_benchmark_episode's with
  /// seed + i at plate_angle_rad (< 0: drawn from the task's range), and with commit_at_goal the
  /// motors go to idle once the goal is reached in flight. Use with_task() to set the airframe
  /// and physics options from it too.
  std::optional<training::TaskConfig> task;
  /// With `task`: fly the task's learning episodes instead (the same start, μ and goal for the
  /// seed; no perch commit, since the trainer's reward decides the goal, training/landing_task.cpp
  /// in learning mode; each ends one physics step after the state where the trainer's rows end,
  /// training::LearningEnd: a terminal state, the learning goal at the scale of the trainer's
  /// demand when one was read, or the learning time limit). For sets that feed
  /// `perch train --source dds`: a benchmark episode's motor cut would enter the trainer's rows as
  /// the policy's doing (issue 18).
  bool learning_episodes = false;

  /// Throws std::invalid_argument naming the bad field and value.
  void validate() const;
  /// Sets `task` and what LandingTask's constructor derives from it: airframe, physics dt, time
  /// limit (episode time + run-on), judge out-of-bounds distance, motors idle after touchdown.
  void with_task(const training::TaskConfig& task_config);
};

/// How one episode ended, as the twin saw it.
struct TwinEpisodeSummary {
  std::uint64_t episode_id = 0;
  std::uint64_t steps = 0;  ///< physics steps run
  std::string outcome;      ///< the judge's outcome, or "aborted"
  double touchdown_speed_mps = -1.0;
  double tilt_error_rad = -1.0;
  std::uint64_t safe_state_entries = 0;  ///< realtime: times the watchdog tripped
  std::uint64_t holds = 0;               ///< realtime: times a late command started the hold
};

/// Runs the twin until its episodes are done, a SHUTDOWN arrives or a signal. Returns the
/// process exit code: 0 done, 2 lockstep timeout (a participant stopped answering),
/// 3 discovery timeout. `summaries` (if given) receives each finished episode.
[[nodiscard]] int run_twin_participant(const TwinParticipantOptions& options, ShutdownSignal& shutdown,
                                       std::vector<TwinEpisodeSummary>* summaries = nullptr);

}  // namespace perch::twin
