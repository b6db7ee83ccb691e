#pragma once
// What the real-time control participant flies when the policy's setpoints stop coming, DDS-free
// so it can be tested without processes (issue 19's kill campaign, docs/reliability.md). A policy
// setpoint (thesis §6.1.3: the policy's position error, added to the position at its tick) is
// meant for one policy tick; on the final approach it lies on or behind the plate, so flying it
// on after the policy died drives the drone into the plate.
//
//   follow   the newest setpoint is younger than brake_after: fly it
//   brake    older than brake_after, younger than hold_after: fly to rest where the drone was when
//            the brake began. Not latched: a setpoint arriving now is followed again (a policy a
//            little late on a loaded machine costs a short brake, not the episode)
//   hold     older than hold_after (the policy died or stalled), or the twin entered its safe state
//            after the policy had flown (the twin's watchdog found control dead or late: when it
//            answers again, the policy's setpoints would act from wherever the safe descent left
//            the drone; in the kill campaign that flew it out of bounds): fly to rest where the
//            drone was when the brake began (or is now), latched for the rest of the episode
//
// Ages are in state time, (k − setpoint step) · dt: the twin's clock, so a control participant
// stopped and continued sees the whole gap.

#include <cstdint>
#include <string>

#include <Eigen/Core>

namespace perch::twin {

struct SetpointGuardParams {
  double dt_s = 0.002;         ///< the twin's physics step, s, > 0
  double brake_after_s = 0.1;  ///< brake once the newest setpoint is older than this, s, > 0; >= hold_after_s: never
  double hold_after_s = 0.25;  ///< hold (latched) once older than this, s, > 0

  /// Throws std::invalid_argument naming the bad field and value.
  void validate() const;
};

class SetpointGuard {
 public:
  enum class Mode { kFollow, kBrake, kHold };
  enum class Change { kNone, kBrakeStarted, kBrakeEnded, kHeld };

  explicit SetpointGuard(SetpointGuardParams params);

  /// New episode: no setpoint yet, following.
  void reset();
  /// Hold at p_W for the rest of the episode now, for `reason` (a control participant that joins
  /// an episode mid-flight: restarted after another control died), and by update() itself.
  void hold_now(const Eigen::Vector3d& p_W, std::string reason);
  /// One answered state: step k at position p_W, the newest setpoint's step, whether the twin
  /// reports its safe state. Call only once the policy has given a setpoint this episode.
  Change update(std::uint64_t k, std::uint64_t setpoint_step, bool twin_safe, const Eigen::Vector3d& p_W);

  [[nodiscard]] Mode mode() const { return mode_; }
  /// Where the brake or the hold flies to (at rest), m; meaningful unless mode() is kFollow.
  [[nodiscard]] const Eigen::Vector3d& rest_position_W() const { return rest_W_; }
  /// Why the hold was latched (for the log); empty while not holding.
  [[nodiscard]] const std::string& reason() const { return reason_; }
  /// Setpoint age when the last brake ended (follow again), s.
  [[nodiscard]] double last_brake_age_s() const { return last_brake_age_s_; }

 private:
  SetpointGuardParams params_;
  Mode mode_ = Mode::kFollow;
  bool flown_ = false;  // a state outside the safe state was answered with the policy's setpoint
  Eigen::Vector3d rest_W_ = Eigen::Vector3d::Zero();
  std::string reason_;
  double last_brake_age_s_ = 0.0;
};

}  // namespace perch::twin
