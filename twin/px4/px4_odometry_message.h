#pragma once
// PX4's VehicleOdometry_ message (px4_msgs, uXRCE-DDS) as the frame conversion reads it
// (px4_frames.h: odometry_to_world): what the bridge does with every sample, and what
// tests/fuzz/fuzz_dds_messages.cpp feeds raw buffers through.

#include "px4_msgs/VehicleOdometry.h"
#include "twin/px4/px4_frames.h"

namespace perch::twin::px4 {

/// The message's fields in doubles; the sample time is timestamp_sample, else timestamp.
[[nodiscard]] Px4Odometry odometry_of(const px4_msgs::msg::dds_::VehicleOdometry_& m);

}  // namespace perch::twin::px4
