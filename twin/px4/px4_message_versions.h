#pragma once
// Which PX4 release's uXRCE-DDS interface a participant speaks (`--px4-version`, docs/px4.md).
//
// PX4 v1.16 versions its messages (msg/versioned/, MESSAGE_VERSION); uxrce_dds_client appends
// "_v<N>" to a topic's name when N ≠ 0 (utilities.hpp, generate_topic_name). Of the topics perch
// uses, only VehicleStatus changes between v1.15 and v1.16: version 1, topic vehicle_status_v1,
// without the two avoidance_system_* fields. VehicleOdometry, VehicleLandDetected, VehicleCommand
// and TrajectorySetpoint are version 0 in v1.16 (same names, same layouts); OffboardControlMode is
// not versioned. PX4's main branch has moved on (VehicleStatus v5, VehicleOdometry v1 with an
// acceleration field, VehicleCommand v2): not supported here, since its layouts keep changing.
// No DDS here: the v1.16 status type is twin/px4/px4_status_v1_type.h.

#include <string>

namespace perch::twin::px4 {

enum class Px4Version { k1_15, k1_16 };

/// "1.15" or "1.16" → the version; throws std::invalid_argument naming the bad value.
[[nodiscard]] Px4Version parse_px4_version(const std::string& text);
[[nodiscard]] const char* to_string(Px4Version version);

/// The vehicle status topic's name (without "rt/fmu/out/"): vehicle_status or vehicle_status_v1.
[[nodiscard]] std::string vehicle_status_topic_name(Px4Version version);

}  // namespace perch::twin::px4
