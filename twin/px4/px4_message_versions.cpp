#include "twin/px4/px4_message_versions.h"

#include <stdexcept>

namespace perch::twin::px4 {

Px4Version parse_px4_version(const std::string& text) {
  if (text == "1.15" || text == "v1.15") return Px4Version::k1_15;
  if (text == "1.16" || text == "v1.16") return Px4Version::k1_16;
  throw std::invalid_argument("--px4-version must be 1.15 or 1.16, got '" + text +
                              "' (PX4 main's versioned layouts keep changing: docs/px4.md)");
}

const char* to_string(Px4Version version) { return version == Px4Version::k1_15 ? "1.15" : "1.16"; }

std::string vehicle_status_topic_name(Px4Version version) {
  // uxrce_dds_client appends "_v<MESSAGE_VERSION>" when it is not 0 (v1.16: VehicleStatus is 1).
  return version == Px4Version::k1_15 ? "vehicle_status" : "vehicle_status_v1";
}

}  // namespace perch::twin::px4
