#pragma once
// PX4 v1.16's VehicleStatus (idl/px4/VehicleStatusV1.idl) under the DDS type name px4_msgs gives
// it, px4_msgs::msg::dds_::VehicleStatus_: the same name as v1.15's, the topic carries the version
// (vehicle_status_v1, twin/px4/px4_message_versions.h). The IDL module is px4_msgs_v1_16 only so
// that both layouts can live in one program.

#include "px4_msgs/VehicleStatusV1PubSubTypes.h"

namespace perch::twin::px4 {

class VehicleStatusV1PubSubType : public px4_msgs_v1_16::msg::dds_::VehicleStatus_PubSubType {
 public:
  VehicleStatusV1PubSubType() { setName("px4_msgs::msg::dds_::VehicleStatus_"); }
};

}  // namespace perch::twin::px4
