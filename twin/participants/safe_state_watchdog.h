#pragma once
// The real-time twin's watchdog and safe state (design.md §6), DDS-free so it can be tested
// without processes: the twin tells it when a command arrived and how the command writer's DDS
// liveliness stands; each physics step it decides whether the newest command may be applied or
// the safe state flies instead (control/safe_descent.h: a controlled descent holding the
// horizontal position where it tripped, righting a drone the held command tumbled).
//
//   trips    the newest command is older than command_timeout (wall clock), none arrived yet, or
//            the writer lost liveliness after the newest command arrived and none is alive now
//            (liveliness trips only as an event: alive_writers() alone reads 0 for a while after
//            the first commands, because a reader learns of AUTOMATIC liveliness after the data;
//            that tripped the safe state 3 ms into a healthy flight)
//   resumes  on the first fresh command after tripping
//   holds    before it trips: once the newest command is older than hold_after (but the
//            watchdog still waits), the twin no longer replays it open loop, torques included,
//            but flies the hold (control/safe_descent.h: brake to a stop where the commands
//            stopped) until a fresh command arrives or the watchdog trips. Replaying a command
//            left behind in a roll reversal tumbled the drone for up to 3.1 m below its path
//            with a 0.25 s timeout; with the hold after 20 ms, 0.04 m (tests/control/safe_descent_test.cpp).

#include <chrono>
#include <cstdint>
#include <string>

#include "control/safe_descent.h"
#include "physics/airframe.h"
#include "physics/rigid_body_state.h"

namespace perch::twin {

struct SafeStateParams {
  double command_timeout_s = 0.1;  ///< newest command older than this trips the watchdog, s, > 0
  double safe_descent_mps = 0.5;   ///< the safe state's descent speed, m/s, > 0
  /// The newest command older than this (and not yet stale) is no longer replayed: the hold
  /// flies instead, s, > 0; >= command_timeout_s: no hold, replay until the trip.
  double hold_after_s = 0.02;
};

/// The command writer's liveliness as the twin's reader sees it.
struct WriterLiveliness {
  std::uint64_t lost_count = 0;  ///< times a writer lost liveliness (monotonic)
  int alive_writers = 0;         ///< writers alive now
};

class SafeStateWatchdog {
 public:
  using Clock = std::chrono::steady_clock;
  enum class Change { kNone, kEntered, kResumed, kHoldStarted, kHoldEnded };

  SafeStateWatchdog(const physics::Airframe& nominal_airframe, const control::GeometricControllerParams& gains,
                    SafeStateParams params);

  /// New episode: no command yet, not in the safe state.
  void reset();
  /// A command was accepted at `now`, with the writer's liveliness at that moment.
  void command_arrived(Clock::time_point now, const WriterLiveliness& liveliness);
  /// Decides for this physics step; on entering the safe state the descent engages at `state`.
  Change update(Clock::time_point now, const WriterLiveliness& liveliness, const physics::RigidBodyState& state);
  [[nodiscard]] bool safe() const { return safe_; }
  /// The hold flies (a late command, not yet stale; see the top of this file).
  [[nodiscard]] bool holding() const { return holding_; }
  /// Why the watchdog last tripped (for the log).
  [[nodiscard]] const std::string& reason() const { return reason_; }
  /// The safe state's or the hold's rotor speeds for this step (call while safe() or
  /// holding()), dt: physics step, s.
  [[nodiscard]] control::RotorVector descent_command(const physics::RigidBodyState& state, double dt);
  [[nodiscard]] const control::SafeDescent& descent() const { return descent_; }

 private:
  SafeStateParams params_;
  control::SafeDescent descent_;
  bool has_command_ = false;
  bool safe_ = false;
  bool holding_ = false;
  Clock::time_point last_command_{};
  Clock::time_point hold_since_{};     // when the running hold started
  std::uint64_t lost_at_command_ = 0;  // liveliness lost count when the newest command arrived
  std::string reason_;
};

}  // namespace perch::twin
