#pragma once
// PX4's commander as `perch px4-sim` models it (docs/px4.md): arming, the navigation state, and the
// offboard rules a companion computer meets. No DDS; times are the vehicle's clock, s.
//
// Rules, from PX4 v1.15 / v1.16 (src/modules/commander):
//  - Offboard signal (HealthAndArmingChecks/checks/offboardCheck.cpp): present while the newest
//    OffboardControlMode_ is younger than COM_OF_LOSS_T (1 s) and asks for some control level.
//    px4-sim flies position control only: a heartbeat without `position` counts as no signal
//    (stated, not silent: heartbeat_rejected()).
//  - Switching to OFFBOARD (VEHICLE_CMD_DO_SET_MODE, param1 1, param2 6) and arming in it need the
//    signal (ModeUtil/mode_requirements.cpp); otherwise the command is refused with the reason.
//  - Offboard loss: the user's intention stays OFFBOARD, the running mode falls back at once to
//    COM_OBL_RC_ACT (default 0: Position mode, which holds where it is), failsafe = true; when the
//    signal returns the vehicle goes back to OFFBOARD (failsafe/framework: WhenConditionClears).
//  - Disarm (VEHICLE_CMD_COMPONENT_ARM_DISARM, param1 0): on the ground, or anywhere with the
//    force code param2 = 21196 (motors stop in the air: the perch commit over PX4, docs/px4.md);
//    auto-disarm COM_DISARM_LAND (2 s) after landing.

#include <cstdint>
#include <string>

namespace perch::twin::px4 {

/// vehicle_status.nav_state values (VehicleStatus_Constants).
enum class NavState : std::uint8_t { kPosCtl = 2, kAutoLoiter = 4, kOffboard = 14, kAutoLand = 18 };
[[nodiscard]] const char* to_string(NavState state);

inline constexpr std::uint32_t kCmdNavLand = 21;        ///< VEHICLE_CMD_NAV_LAND
inline constexpr std::uint32_t kCmdDoSetMode = 176;     ///< VEHICLE_CMD_DO_SET_MODE
inline constexpr std::uint32_t kCmdArmDisarm = 400;     ///< VEHICLE_CMD_COMPONENT_ARM_DISARM
inline constexpr float kForceDisarmCode = 21196.0f;     ///< param2 of a forced arm/disarm
inline constexpr float kCustomMainModePosCtl = 3.0f;    ///< PX4_CUSTOM_MAIN_MODE_POSCTL
inline constexpr float kCustomMainModeOffboard = 6.0f;  ///< PX4_CUSTOM_MAIN_MODE_OFFBOARD

struct CommanderParams {
  double offboard_loss_timeout_s = 1.0;  ///< COM_OF_LOSS_T, s, (0, 60]
  /// COM_OBL_RC_ACT: 0 Position mode (hold), 4 Land, 5 Hold (auto loiter). Others are not modelled.
  int offboard_loss_action = 0;
  double disarm_after_land_s = 2.0;  ///< COM_DISARM_LAND, s, > 0

  /// Throws std::invalid_argument naming the bad field and value.
  void validate() const;
};

/// A vehicle command's fate, with PX4's wording of why it was refused.
struct CommandResult {
  bool accepted = false;
  std::string reason;  ///< "" when accepted
};

class Commander {
 public:
  /// Starts armed or not, in `mode` (the intention and the running mode).
  Commander(const CommanderParams& params, bool armed, NavState mode);

  /// An OffboardControlMode_ heartbeat at time t. Only position control is flown: a heartbeat
  /// without `position` (or with another level besides) is counted and does not keep the signal.
  void on_offboard_heartbeat(double t, bool position, bool other_levels);
  /// A VehicleCommand_ at time t (command id, param1, param2); `landed` from the land detector.
  [[nodiscard]] CommandResult on_command(double t, std::uint32_t command, float param1, float param2, bool landed);
  /// Advances the failsafe and auto-disarm rules to time t.
  void update(double t, bool landed);

  [[nodiscard]] bool armed() const { return armed_; }
  [[nodiscard]] NavState nav_state() const { return nav_state_; }
  [[nodiscard]] NavState user_intention() const { return intention_; }
  [[nodiscard]] bool failsafe() const { return failsafe_; }
  [[nodiscard]] bool offboard_signal(double t) const;
  /// Time of the last nav_state or arming change, s (vehicle_status.nav_state_timestamp).
  [[nodiscard]] double last_change_s() const { return last_change_s_; }
  [[nodiscard]] std::uint64_t heartbeats_rejected() const { return heartbeats_rejected_; }

 private:
  void set_mode(double t, NavState running);

  CommanderParams params_;
  bool armed_;
  NavState intention_;
  NavState nav_state_;
  bool failsafe_ = false;
  bool has_heartbeat_ = false;
  double last_heartbeat_s_ = 0.0;
  double landed_since_s_ = -1.0;
  double last_change_s_ = 0.0;
  std::uint64_t heartbeats_rejected_ = 0;
};

}  // namespace perch::twin::px4
