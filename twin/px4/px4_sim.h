#pragma once
// `perch px4-sim` (docs/px4.md): a PX4-interface vehicle in perch's twin, the stand-in for PX4
// SITL on machines where PX4 cannot be built. It speaks PX4's uXRCE-DDS topics with PX4's QoS
// (idl/qos_profiles.xml px4_writer / px4_reader) and message layouts (--px4-version):
//
//   out  rt/[<px4_ns>/]fmu/out/vehicle_odometry       (100 Hz, NED/FRD, timestamps in µs of the vehicle clock)
//        rt/[<px4_ns>/]fmu/out/vehicle_status[_v1]    (5 Hz and on every change: arming, nav state, failsafe)
//        rt/[<px4_ns>/]fmu/out/vehicle_land_detected  (1 Hz and on every change)
//   in   rt/[<px4_ns>/]fmu/in/offboard_control_mode   (the heartbeat, position control only)
//        rt/[<px4_ns>/]fmu/in/trajectory_setpoint     (flown in OFFBOARD)
//        rt/[<px4_ns>/]fmu/in/vehicle_command         (arm / disarm / mode / land)
//
// and flies perch's Bullet twin (airframe, contact, landing judge) with PX4's controller cascade
// and commander rules (px4_vehicle.h), in real time. Flights: each starts hovering in Position
// mode at the landing benchmark's start for (seed + i, plate angle), turned to a start heading
// (random unless given); a simulated pilot switches to OFFBOARD after a random delay (retrying
// while PX4 would refuse: no heartbeat yet); the flight ends when the judge decides or
// flight_timeout_s after engagement; one line per flight and a summary at the end.

#include <cstdint>
#include <optional>
#include <string>

#include "twin/px4/px4_frames.h"
#include "twin/px4/px4_message_versions.h"
#include "twin/px4/px4_vehicle.h"

namespace perch::twin {

class ShutdownSignal;

struct Px4SimOptions {
  std::string px4_ns;  ///< uxrce_dds_client namespace ("" for rt/fmu/...)
  int domain_id = 0;   ///< DDS domain, 0..232
  px4::Px4Version version = px4::Px4Version::k1_15;
  std::string task_config;                       ///< training config TOML of the task ("": defaults): airframe, starts
  double plate_angle_rad = 0.39269908169872414;  ///< π/8, rad, [0, π/2)
  int flights = 1;                               ///< flights to fly, ≥ 1
  std::uint64_t seed = 1;                        ///< flight i: the benchmark start of seed + i
  bool randomize = false;                        ///< draw μ per flight (the task's randomization ranges)
  px4::WorldAlignment alignment;                 ///< where PX4's local NED origin lies in perch's world W
  std::optional<double> heading_rad;             ///< start yaw in W; none: uniform in [−π, π) per flight
  double engage_min_s = 0.5;                     ///< the pilot switches to OFFBOARD after U(min, max) s, ≥ 0
  double engage_max_s = 3.0;
  bool pilot = true;                ///< false: only a VehicleCommand_ switches modes
  double flight_timeout_s = 15.0;   ///< after engagement, s, > 0 (the bridge ends its episode after 6 s)
  double odometry_rate_hz = 100.0;  ///< vehicle_odometry rate, Hz, [10, 500]
  px4::Px4VehicleOptions vehicle;   ///< MPC_* / MC_* / COM_* parameters
  std::string results_file;         ///< when set, one JSON object per flight (JSON lines)

  /// Throws std::invalid_argument naming the bad field and value.
  void validate() const;
};

/// Flies the flights in real time; exit 0 when all were flown, 128 + signal when interrupted.
[[nodiscard]] int run_px4_sim(const Px4SimOptions& options, ShutdownSignal& shutdown);

}  // namespace perch::twin
