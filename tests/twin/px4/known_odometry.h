#pragma once
// A known pose in PX4's frames, shared by the bridge and CDR layout tests: 2 m north, 1 m east,
// 3 m up, heading east (yaw 90° in NED), moving north-west and sinking, turning right. Values exact
// in float except the quaternion.
#include <cmath>
#include <cstdint>
#include <numbers>

#include "px4_msgs/VehicleOdometryPubSubTypes.h"

namespace perch::twin::test {

inline px4_msgs::msg::dds_::VehicleOdometry_ known_odometry(std::uint64_t t_us) {
  namespace px4msg = px4_msgs::msg::dds_;
  constexpr double kPi = std::numbers::pi;
  px4msg::VehicleOdometry_ o;
  o.timestamp(t_us);
  o.timestamp_sample(t_us);
  o.pose_frame(px4msg::VehicleOdometry_Constants::POSE_FRAME_NED);
  o.position({2.0f, 1.0f, -3.0f});
  o.q({static_cast<float>(std::cos(kPi / 4)), 0.0f, 0.0f, static_cast<float>(std::sin(kPi / 4))});
  o.velocity_frame(px4msg::VehicleOdometry_Constants::VELOCITY_FRAME_NED);
  o.velocity({0.5f, -0.25f, 0.125f});
  o.angular_velocity({0.0625f, 0.125f, 0.5f});
  return o;
}

}  // namespace perch::twin::test
