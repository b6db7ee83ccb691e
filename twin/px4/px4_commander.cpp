#include "twin/px4/px4_commander.h"

#include <cmath>
#include <stdexcept>

namespace perch::twin::px4 {

const char* to_string(NavState state) {
  switch (state) {
    case NavState::kPosCtl: return "POSCTL";
    case NavState::kAutoLoiter: return "AUTO_LOITER";
    case NavState::kOffboard: return "OFFBOARD";
    case NavState::kAutoLand: return "AUTO_LAND";
  }
  return "UNKNOWN";
}

void CommanderParams::validate() const {
  if (!(offboard_loss_timeout_s > 0.0 && offboard_loss_timeout_s <= 60.0)) {
    throw std::invalid_argument("px4 commander: COM_OF_LOSS_T must be in (0, 60] s, got " +
                                std::to_string(offboard_loss_timeout_s));
  }
  if (offboard_loss_action != 0 && offboard_loss_action != 4 && offboard_loss_action != 5) {
    throw std::invalid_argument("px4 commander: COM_OBL_RC_ACT must be 0 (position), 4 (land) or 5 (hold), got " +
                                std::to_string(offboard_loss_action));
  }
  if (!(disarm_after_land_s > 0.0)) {
    throw std::invalid_argument("px4 commander: COM_DISARM_LAND must be > 0 s, got " +
                                std::to_string(disarm_after_land_s));
  }
}

Commander::Commander(const CommanderParams& params, bool armed, NavState mode)
    : params_(params), armed_(armed), intention_(mode), nav_state_(mode) {
  params_.validate();
}

void Commander::on_offboard_heartbeat(double t, bool position, bool other_levels) {
  if (!position || other_levels) {
    ++heartbeats_rejected_;
    return;
  }
  has_heartbeat_ = true;
  last_heartbeat_s_ = t;
}

bool Commander::offboard_signal(double t) const {
  return has_heartbeat_ && t < last_heartbeat_s_ + params_.offboard_loss_timeout_s;
}

void Commander::set_mode(double t, NavState running) {
  if (running != nav_state_) last_change_s_ = t;
  nav_state_ = running;
}

CommandResult Commander::on_command(double t, std::uint32_t command, float param1, float param2, bool landed) {
  update(t, landed);
  switch (command) {
    case kCmdDoSetMode: {
      if (param1 != 1.0f) return {false, "DO_SET_MODE: only custom modes (param1 1) are modelled"};
      if (param2 == kCustomMainModeOffboard) {
        if (!offboard_signal(t)) return {false, "offboard mode refused: no offboard signal (OffboardControlMode)"};
        intention_ = NavState::kOffboard;
        failsafe_ = false;
        set_mode(t, NavState::kOffboard);
        return {true, ""};
      }
      if (param2 == kCustomMainModePosCtl) {
        intention_ = NavState::kPosCtl;
        failsafe_ = false;
        set_mode(t, NavState::kPosCtl);
        return {true, ""};
      }
      return {false, "DO_SET_MODE: main mode " + std::to_string(param2) + " is not modelled (3 position, 6 offboard)"};
    }
    case kCmdNavLand:
      intention_ = NavState::kAutoLand;
      failsafe_ = false;
      set_mode(t, NavState::kAutoLand);
      return {true, ""};
    case kCmdArmDisarm: {
      const bool forced = param2 == kForceDisarmCode;
      if (param1 == 1.0f) {
        if (armed_) return {true, ""};
        if (intention_ == NavState::kOffboard && !offboard_signal(t)) {
          return {false, "arming refused: no offboard signal (OffboardControlMode)"};
        }
        armed_ = true;
        last_change_s_ = t;
        return {true, ""};
      }
      if (param1 == 0.0f) {
        if (!armed_) return {true, ""};
        if (!landed && !forced) return {false, "disarming refused: not landed (force with param2 21196)"};
        armed_ = false;
        last_change_s_ = t;
        return {true, ""};
      }
      return {false, "ARM_DISARM: param1 must be 0 or 1, got " + std::to_string(param1)};
    }
    default: return {false, "command " + std::to_string(command) + " is not modelled"};
  }
}

void Commander::update(double t, bool landed) {
  if (intention_ == NavState::kOffboard) {
    const bool signal = offboard_signal(t);
    if (!signal && !failsafe_) {
      failsafe_ = true;
      const NavState fallback = params_.offboard_loss_action == 4   ? NavState::kAutoLand
                                : params_.offboard_loss_action == 5 ? NavState::kAutoLoiter
                                                                    : NavState::kPosCtl;
      set_mode(t, fallback);
    } else if (signal && failsafe_) {
      failsafe_ = false;
      set_mode(t, NavState::kOffboard);
    }
  }
  if (armed_ && landed) {
    if (landed_since_s_ < 0.0) landed_since_s_ = t;
    if (t - landed_since_s_ >= params_.disarm_after_land_s) {
      armed_ = false;
      last_change_s_ = t;
    }
  } else {
    landed_since_s_ = -1.0;
  }
}

}  // namespace perch::twin::px4
