#include "twin/participants/setpoint_guard.h"

#include <cstdio>
#include <stdexcept>

namespace perch::twin {

void SetpointGuardParams::validate() const {
  const auto bad = [](const std::string& what) { throw std::invalid_argument("setpoint guard: " + what); };
  if (!(dt_s > 0)) bad("dt must be > 0 s, got " + std::to_string(dt_s));
  if (!(brake_after_s > 0)) bad("brake-after must be > 0 s, got " + std::to_string(brake_after_s));
  if (!(hold_after_s > 0)) bad("setpoint timeout must be > 0 s, got " + std::to_string(hold_after_s));
}

SetpointGuard::SetpointGuard(SetpointGuardParams params) : params_(params) { params_.validate(); }

void SetpointGuard::reset() {
  mode_ = Mode::kFollow;
  flown_ = false;
  reason_.clear();
  last_brake_age_s_ = 0.0;
}

void SetpointGuard::hold_now(const Eigen::Vector3d& p_W, std::string reason) {
  rest_W_ = p_W;
  reason_ = std::move(reason);
  mode_ = Mode::kHold;
}

SetpointGuard::Change SetpointGuard::update(std::uint64_t k, std::uint64_t setpoint_step, bool twin_safe,
                                            const Eigen::Vector3d& p_W) {
  if (mode_ == Mode::kHold) return Change::kNone;  // latched for the rest of the episode
  const double age_s = k > setpoint_step ? static_cast<double>(k - setpoint_step) * params_.dt_s : 0.0;
  char buf[128];
  // The hold rests where a running brake began, else where the drone is.
  const Eigen::Vector3d rest = mode_ == Mode::kBrake ? rest_W_ : p_W;
  if (twin_safe && flown_) {
    std::snprintf(buf, sizeof buf, "the twin entered its safe state (newest setpoint %.0f ms old)", age_s * 1e3);
    hold_now(rest, buf);
    return Change::kHeld;
  }
  if (age_s > params_.hold_after_s) {
    std::snprintf(buf, sizeof buf, "no policy setpoint for %.0f ms", params_.hold_after_s * 1e3);
    hold_now(rest, buf);
    return Change::kHeld;
  }
  const bool late = age_s > params_.brake_after_s && params_.brake_after_s < params_.hold_after_s;
  if (late && mode_ == Mode::kFollow) {
    rest_W_ = p_W;
    mode_ = Mode::kBrake;
    return Change::kBrakeStarted;
  }
  if (!late && mode_ == Mode::kBrake) {
    mode_ = Mode::kFollow;
    flown_ = flown_ || !twin_safe;
    return Change::kBrakeEnded;
  }
  if (mode_ == Mode::kBrake) last_brake_age_s_ = age_s;
  flown_ = flown_ || (mode_ == Mode::kFollow && !twin_safe);
  return Change::kNone;
}

}  // namespace perch::twin
