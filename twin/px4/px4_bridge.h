#pragma once
// The real-drone bridge (`perch px4-bridge`, design.md §6, docs/px4.md): PX4's uXRCE-DDS topics on
// one side, the topics a perch twin set uses on the other, so the policy participant flies a real
// drone unchanged. DDS glue only; the frame math is twin/px4/px4_frames.h.
//
//   rt/[<px4_ns>/]fmu/out/vehicle_odometry  (VehicleOdometry_, NED/FRD)
//        → rt/<ns>/perch/drone_state       (DroneState_, ENU/FLU, twin_mode REALTIME or SAFE)
//   rt/<ns>/perch/position_setpoint         (PositionSetpoint_, W)
//        → rt/[<px4_ns>/]fmu/in/trajectory_setpoint   (TrajectorySetpoint_, NED, NaN = unused)
//        + rt/[<px4_ns>/]fmu/in/offboard_control_mode (heartbeat, position control)
//   optional (--arm-and-offboard): rt/[<px4_ns>/]fmu/in/vehicle_command (offboard mode, arm)
//   optional (--goal): rt/<ns>/perch/landing_goal (LandingGoal_, latched), the measured landing
//            point of the real camera with the goal convention of the landing task
//
// Safety: the offboard heartbeat (and the trajectory setpoint with it) is published at the
// heartbeat rate only while the newest setpoint is younger than the setpoint timeout, its writer is
// alive (DDS liveliness) and odometry is fresh. Otherwise the bridge stops both, logs why, and
// marks every DroneState_ TWIN_MODE_SAFE; PX4 then takes its own offboard-loss failsafe
// (COM_OF_LOSS_T, COM_OBL_RC_ACT). Fresh setpoints resume the heartbeat (logged "resumed"); PX4
// does not re-enter offboard by itself after a failsafe.
//
// Not done (docs/px4.md): VehicleStatus and command acknowledgements are not read (the bridge does
// not know whether PX4 is armed or in offboard); rotor speeds and contact are not measured
// (DroneState_ carries zeros and false); tested against a fake PX4 only, never a real one.

#include <cstdint>
#include <optional>
#include <string>

#include "twin/px4/px4_frames.h"

namespace perch::twin {

class ShutdownSignal;

struct Px4BridgeOptions {
  std::string ns = "real0";         ///< perch namespace of the drone's set (rt/<ns>/perch/...)
  std::string px4_ns;               ///< PX4's uxrce_dds_client namespace (-n), "" for none (rt/fmu/...)
  int domain_id = 0;                ///< DDS domain, 0..232 (PX4's UXRCE_DDS_DOM_ID, default 0)
  double setpoint_timeout_s = 0.5;  ///< older setpoints stop the heartbeat, s, (0, 5]
  double odometry_timeout_s = 0.5;  ///< older odometry stops the heartbeat, s, (0, 5]
  double heartbeat_rate_hz = 20.0;  ///< OffboardControlMode_ rate while fresh, Hz, [10, 200]
  px4::WorldAlignment alignment;    ///< where PX4's local NED origin sits in perch's world
  std::uint64_t episode_id = 1;     ///< episode id stamped on every DroneState_ (one flight)
  /// DroneState_.step = round(time_s / step_dt): the twin's physics-step index for the same drone
  /// time, so consumers that count steps (the policy ticks every N steps) keep the twin's time base
  /// whatever PX4's odometry rate. Steps strictly increase; gaps are normal. s, (0, 0.1].
  double step_dt_s = 0.002;
  int rotor_count = 4;            ///< length of DroneState_.rotor_speed_radps (zeros: not measured)
  bool arm_and_offboard = false;  ///< send VehicleCommand_ offboard mode + arm once heartbeats flow
  int px4_system_id = 1;          ///< MAV_SYS_ID of the vehicle (VehicleCommand_ target), 1..255
  /// When set, the LandingGoal_ published (latched) for `episode_id`: this position in W, m, at rest
  /// (v = 0, ω = 0) with z_B along the plate normal (0, sin θ, cos θ) (training::landing_goal).
  std::optional<Eigen::Vector3d> goal_p_W;
  double plate_angle_rad = 0.0;  ///< θ of the real plate (physics/scene.h sign), rad, |θ| < π/2

  /// Throws std::invalid_argument naming the bad field and value.
  void validate() const;
};

/// "rt/fmu/<direction>/<name>" or "rt/<px4_ns>/fmu/<direction>/<name>" (PX4's topic names).
[[nodiscard]] std::string px4_topic(const std::string& px4_ns, const std::string& direction, const std::string& name);

/// Runs until a signal (exit 128 + signal number).
[[nodiscard]] int run_px4_bridge(const Px4BridgeOptions& options, ShutdownSignal& shutdown);

}  // namespace perch::twin
