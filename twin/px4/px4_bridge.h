#pragma once
// The real-drone bridge (`perch px4-bridge`, design.md §6, docs/px4.md): PX4's uXRCE-DDS topics on
// one side, the topics a perch twin set uses on the other, so the policy participant flies a real
// drone unchanged. DDS glue only; the frame math is twin/px4/px4_frames.h, the episode and safety
// rules twin/px4/px4_offboard_session.h.
//
//   rt/[<px4_ns>/]fmu/out/vehicle_odometry        (VehicleOdometry_, NED/FRD)
//        → rt/<ns>/perch/drone_state and observed_state (DroneState_, ENU/FLU), during an episode
//   rt/[<px4_ns>/]fmu/out/vehicle_status[_v1]     (VehicleStatus_ of --px4-version: armed, nav state)
//   rt/[<px4_ns>/]fmu/out/vehicle_land_detected   (contact: no perch commit after it)
//   rt/<ns>/perch/position_setpoint               (PositionSetpoint_, W)
//        → rt/[<px4_ns>/]fmu/in/trajectory_setpoint   (TrajectorySetpoint_, NED)
//        + rt/[<px4_ns>/]fmu/in/offboard_control_mode (heartbeat, position control)
//   rt/[<px4_ns>/]fmu/in/vehicle_command          (the perch commit's forced disarm; with
//        --arm-and-offboard also offboard mode and arm)
//   rt/<ns>/perch/landing_goal                    (LandingGoal_, latched, per episode, with --goal)
//
// Episodes: PX4 engaging OFFBOARD (read from vehicle_status) starts one; the bridge first turns the
// vehicle to the heading the policy was trained at, then the episode clock starts at 0 (docs/px4.md).
// Safety: the heartbeat flows only while odometry is fresh and a policy participant is alive, and
// in an episode only while its setpoints are fresh; otherwise the bridge stops it, logs why, and
// marks DroneState_ TWIN_MODE_SAFE; PX4 then takes its offboard-loss failsafe (COM_OF_LOSS_T,
// COM_OBL_RC_ACT).
//
// Not done (docs/px4.md): command acknowledgements are not read; rotor speeds and contact are not
// in DroneState_ (zeros and false); flown against px4-sim (PX4's interface and controller
// structure in perch's twin) and a fake PX4, never a real PX4.

#include <cstdint>
#include <optional>
#include <string>

#include "twin/px4/px4_frames.h"
#include "twin/px4/px4_message_versions.h"

namespace perch::twin {

class ShutdownSignal;

struct Px4BridgeOptions {
  std::string ns = "real0";  ///< perch namespace of the drone's set (rt/<ns>/perch/...)
  std::string px4_ns;        ///< PX4's uxrce_dds_client namespace (-n), "" for none (rt/fmu/...)
  int domain_id = 0;         ///< DDS domain, 0..232 (PX4's UXRCE_DDS_DOM_ID, default 0)
  /// PX4's topics on a participant of their own, in this domain (default: `domain_id`, on the same
  /// participant as perch's topics unless px4_no_security or px4_profile asks for another).
  std::optional<int> px4_domain_id;
  /// PX4's side without DDS Security even when perch's side has it (--security): for a
  /// uXRCE-DDS agent that is not configured for the secure domain (docs/security.md, "PX4's side").
  bool px4_no_security = false;
  std::string px4_profile;          ///< Fast DDS participant profile of PX4's side ("": as perch's side)
  double setpoint_timeout_s = 0.5;  ///< older setpoints stop the heartbeat, s, (0, 5]
  double odometry_timeout_s = 0.5;  ///< older odometry stops the heartbeat, s, (0, 5]
  double heartbeat_rate_hz = 20.0;  ///< OffboardControlMode_ rate while fresh, Hz, [10, 200]
  px4::WorldAlignment alignment;    ///< where PX4's local NED origin sits in perch's world
  std::uint64_t episode_id = 1;     ///< the first episode's id; each OFFBOARD engagement starts the next
  px4::Px4Version px4_version = px4::Px4Version::k1_15;  ///< PX4 release of the topics and layouts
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
  /// --goal: force-disarm PX4 the first time an odometry sample in flight meets the landing
  /// contract's goal tolerance (the perch commit, as the benchmark flies it: motors cut at the goal).
  bool commit_at_goal = true;
  /// Training config whose task gives the goal tolerance of the commit ("": the defaults).
  std::string task_config;
  double align_timeout_s = 8.0;  ///< start the episode after this even if the heading is not aligned, s

  /// Throws std::invalid_argument naming the bad field and value.
  void validate() const;
};

/// "rt/fmu/<direction>/<name>" or "rt/<px4_ns>/fmu/<direction>/<name>" (PX4's topic names).
[[nodiscard]] std::string px4_topic(const std::string& px4_ns, const std::string& direction, const std::string& name);

/// Runs until a signal (exit 128 + signal number).
[[nodiscard]] int run_px4_bridge(const Px4BridgeOptions& options, ShutdownSignal& shutdown);

}  // namespace perch::twin
