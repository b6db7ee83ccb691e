#include "twin/participants/safe_state_watchdog.h"

#include <stdexcept>

#include <cstdio>

namespace perch::twin {

SafeStateWatchdog::SafeStateWatchdog(const physics::Airframe& nominal_airframe,
                                     const control::GeometricControllerParams& gains, SafeStateParams params)
    : params_(params), descent_(nominal_airframe, gains, control::SafeDescentParams{params.safe_descent_mps}) {
  if (!(params.command_timeout_s > 0)) {
    throw std::invalid_argument("watchdog: command timeout must be > 0 s, got " +
                                std::to_string(params.command_timeout_s));
  }
  if (!(params.hold_after_s > 0)) {
    throw std::invalid_argument("watchdog: hold-after must be > 0 s, got " + std::to_string(params.hold_after_s));
  }
}

void SafeStateWatchdog::reset() {
  has_command_ = false;
  safe_ = false;
  holding_ = false;
  reason_.clear();
}

void SafeStateWatchdog::command_arrived(Clock::time_point now, const WriterLiveliness& liveliness) {
  has_command_ = true;
  last_command_ = now;
  lost_at_command_ = liveliness.lost_count;
}

SafeStateWatchdog::Change SafeStateWatchdog::update(Clock::time_point now, const WriterLiveliness& liveliness,
                                                    const physics::RigidBodyState& state) {
  const auto age = now - last_command_;
  const bool alive = liveliness.lost_count == lost_at_command_ || liveliness.alive_writers > 0;
  const auto timeout =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(params_.command_timeout_s));
  const bool fresh = has_command_ && age <= timeout && alive;
  const auto hold_after =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(params_.hold_after_s));
  if (!safe_ && !fresh) {
    safe_ = true;
    descent_.engage(state);
    if (!has_command_) {
      reason_ = "no rotor_command yet";
    } else if (alive) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "newest rotor_command is %.0f ms old (limit %.0f ms)",
                    std::chrono::duration<double, std::milli>(age).count(), params_.command_timeout_s * 1e3);
      reason_ = buf;
    } else {
      reason_ = "rotor_command writer lost DDS liveliness (alive " + std::to_string(liveliness.alive_writers) +
                ", lost " + std::to_string(liveliness.lost_count) + " times)";
    }
    if (holding_) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "; held position for the last %.0f ms",
                    std::chrono::duration<double, std::milli>(now - hold_since_).count());
      reason_ += buf;
      holding_ = false;
    }
    return Change::kEntered;
  }
  if (safe_ && !fresh) return Change::kNone;
  // The newest command is fresh: replay it, or hold if it is late (also right after resuming on
  // regained liveliness with an old command).
  const bool late = age > hold_after && params_.hold_after_s < params_.command_timeout_s;
  if (safe_) {
    safe_ = false;
    holding_ = late;
    if (late) {
      descent_.hold(state);
      hold_since_ = now;
    }
    return Change::kResumed;
  }
  if (late && !holding_) {
    holding_ = true;
    descent_.hold(state);
    hold_since_ = now;
    return Change::kHoldStarted;
  }
  if (!late && holding_) {
    holding_ = false;
    return Change::kHoldEnded;
  }
  return Change::kNone;
}

control::RotorVector SafeStateWatchdog::descent_command(const physics::RigidBodyState& state, double dt) {
  return descent_.update(state, dt).rotor_speed_radps;
}

}  // namespace perch::twin
