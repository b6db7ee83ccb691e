#include "twin/px4/px4_odometry_message.h"

#include <array>
#include <cstddef>

namespace perch::twin::px4 {

namespace {

template <std::size_t N>
Eigen::Matrix<double, static_cast<int>(N), 1> widen(const std::array<float, N>& a) {
  Eigen::Matrix<double, static_cast<int>(N), 1> v;
  for (std::size_t i = 0; i < N; ++i) v[static_cast<int>(i)] = a[i];
  return v;
}

}  // namespace

Px4Odometry odometry_of(const px4_msgs::msg::dds_::VehicleOdometry_& m) {
  Px4Odometry od;
  od.timestamp_sample_us = m.timestamp_sample() != 0 ? m.timestamp_sample() : m.timestamp();
  od.pose_frame = m.pose_frame();
  od.position = widen(m.position());
  od.q_wxyz = widen(m.q());
  od.velocity_frame = m.velocity_frame();
  od.velocity = widen(m.velocity());
  od.angular_velocity = widen(m.angular_velocity());
  return od;
}

}  // namespace perch::twin::px4
