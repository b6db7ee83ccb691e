// The CDR bytes of the PX4 types (idl/px4/) as PX4's uxrce_dds_client lays them out: every field
// the bridge and px4-sim use at the offset the .msg files and CDR alignment give, for v1.15 and for
// v1.16's VehicleStatus (twin/px4/px4_message_versions.h).
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include <gtest/gtest.h>

#include "px4_msgs/OffboardControlModePubSubTypes.h"
#include "px4_msgs/TrajectorySetpointPubSubTypes.h"
#include "px4_msgs/VehicleCommandPubSubTypes.h"
#include "px4_msgs/VehicleLandDetectedPubSubTypes.h"
#include "px4_msgs/VehicleOdometryPubSubTypes.h"
#include "px4_msgs/VehicleStatusPubSubTypes.h"
#include "tests/twin/px4/known_odometry.h"
#include "twin/px4/px4_message_versions.h"
#include "twin/px4/px4_status_v1_type.h"

namespace perch::twin {
namespace {

namespace px4msg = px4_msgs::msg::dds_;

using test::known_odometry;

// CDR bytes of the px4 types as PX4's client lays them out (msg field order, natural alignment,
// little endian after the 4-byte encapsulation header): guards the IDL against field reordering or
// type changes that would silently mis-decode PX4's data. Offsets follow the v1.15 .msg files.
template <class PubSubType>
std::vector<std::uint8_t> cdr_bytes(typename PubSubType::type sample) {
  PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.m_typeSize);
  EXPECT_TRUE(type.serialize(&sample, &payload));
  return {payload.data + 4, payload.data + payload.length};  // skip the encapsulation header
}
template <class T>
T at(const std::vector<std::uint8_t>& b, std::size_t offset) {
  T v;
  std::memcpy(&v, b.data() + offset, sizeof(T));
  return v;
}

TEST(Px4Types, CdrLayoutMatchesPx4Msgs) {
  auto o = known_odometry(0x0102030405060708ULL);
  o.timestamp_sample(42);
  o.reset_counter(7);
  o.quality(-3);
  const auto odo = cdr_bytes<px4msg::VehicleOdometry_PubSubType>(o);
  ASSERT_GE(odo.size(), 114u);
  EXPECT_EQ(at<std::uint64_t>(odo, 0), 0x0102030405060708ULL);  // timestamp
  EXPECT_EQ(at<std::uint64_t>(odo, 8), 42u);                    // timestamp_sample
  EXPECT_EQ(odo[16], 1);                                        // pose_frame, then 3 bytes padding
  EXPECT_EQ(at<float>(odo, 20), 2.0f);                          // position[0]
  EXPECT_EQ(at<float>(odo, 28), -3.0f);                         // position[2]
  EXPECT_EQ(at<float>(odo, 44), o.q()[3]);                      // q[3]
  EXPECT_EQ(odo[48], 1);                                        // velocity_frame, 3 bytes padding
  EXPECT_EQ(at<float>(odo, 52), 0.5f);                          // velocity[0]
  EXPECT_EQ(at<float>(odo, 72), 0.5f);                          // angular_velocity[2]
  EXPECT_EQ(odo[112], 7);                                       // reset_counter (after 3 variances)
  EXPECT_EQ(static_cast<std::int8_t>(odo[113]), -3);            // quality

  px4msg::TrajectorySetpoint_ t;
  t.timestamp(9);
  t.position({1.0f, 2.0f, 3.0f});
  t.jerk({0.0f, 0.0f, 12.0f});
  t.yaw(0.25f);
  t.yawspeed(-1.0f);
  const auto traj = cdr_bytes<px4msg::TrajectorySetpoint_PubSubType>(t);
  ASSERT_GE(traj.size(), 64u);
  EXPECT_EQ(at<float>(traj, 8), 1.0f);    // position[0]
  EXPECT_EQ(at<float>(traj, 52), 12.0f);  // jerk[2]
  EXPECT_EQ(at<float>(traj, 56), 0.25f);  // yaw
  EXPECT_EQ(at<float>(traj, 60), -1.0f);  // yawspeed

  px4msg::OffboardControlMode_ m;
  m.position(true);
  m.direct_actuator(true);
  const auto mode = cdr_bytes<px4msg::OffboardControlMode_PubSubType>(m);
  ASSERT_GE(mode.size(), 15u);
  EXPECT_EQ(mode[8], 1);   // position
  EXPECT_EQ(mode[9], 0);   // velocity
  EXPECT_EQ(mode[14], 1);  // direct_actuator

  px4msg::VehicleCommand_ c;
  c.param5(1.5);
  c.param7(2.5f);
  c.command(400);
  c.target_system(1);
  c.source_component(0x1234);
  c.from_external(true);
  const auto cmd = cdr_bytes<px4msg::VehicleCommand_PubSubType>(c);
  ASSERT_GE(cmd.size(), 56u);
  EXPECT_EQ(at<double>(cmd, 24), 1.5);            // param5 (8-aligned)
  EXPECT_EQ(at<float>(cmd, 40), 2.5f);            // param7
  EXPECT_EQ(at<std::uint32_t>(cmd, 44), 400u);    // command
  EXPECT_EQ(cmd[48], 1);                          // target_system
  EXPECT_EQ(at<std::uint16_t>(cmd, 52), 0x1234);  // source_component: uint16 (v1.15), 2-aligned
  EXPECT_EQ(cmd[55], 1);                          // from_external

  // VehicleStatus: v1.15's 41 fields, and v1.16's (MESSAGE_VERSION 1) without the two
  // avoidance_system_* bools: the tail moves 2 bytes up, everything before stays.
  px4msg::VehicleStatus_ v15;
  v15.timestamp(11);
  v15.arming_state(2);
  v15.nav_state_timestamp(13);
  v15.nav_state(14);
  v15.valid_nav_states_mask(0xAABBCCDD);
  v15.failsafe(true);
  v15.system_id(1);
  v15.parachute_system_healthy(true);
  v15.avoidance_system_valid(true);
  v15.pre_flight_checks_pass(true);
  const auto st15 = cdr_bytes<px4msg::VehicleStatus_PubSubType>(v15);
  ASSERT_EQ(st15.size(), 82u);
  EXPECT_EQ(at<std::uint64_t>(st15, 0), 11u);           // timestamp
  EXPECT_EQ(st15[24], 2);                               // arming_state
  EXPECT_EQ(at<std::uint64_t>(st15, 32), 13u);          // nav_state_timestamp (8-aligned)
  EXPECT_EQ(st15[41], 14);                              // nav_state
  EXPECT_EQ(at<std::uint32_t>(st15, 44), 0xAABBCCDDu);  // valid_nav_states_mask (4-aligned)
  EXPECT_EQ(st15[56], 1);                               // failsafe
  EXPECT_EQ(st15[67], 1);                               // system_id
  EXPECT_EQ(st15[76], 1);                               // parachute_system_healthy
  EXPECT_EQ(st15[78], 1);                               // avoidance_system_valid
  EXPECT_EQ(st15[81], 1);                               // pre_flight_checks_pass
  px4_msgs_v1_16::msg::dds_::VehicleStatus_ v16;
  v16.arming_state(2);
  v16.nav_state(14);
  v16.parachute_system_healthy(true);
  v16.pre_flight_checks_pass(true);
  const auto st16 = cdr_bytes<px4::VehicleStatusV1PubSubType>(v16);
  ASSERT_EQ(st16.size(), 80u);
  EXPECT_EQ(st16[24], 2);   // arming_state
  EXPECT_EQ(st16[41], 14);  // nav_state
  EXPECT_EQ(st16[76], 1);   // parachute_system_healthy
  EXPECT_EQ(st16[79], 1);   // pre_flight_checks_pass
  EXPECT_STREQ(px4::VehicleStatusV1PubSubType().getName(), "px4_msgs::msg::dds_::VehicleStatus_");
  EXPECT_EQ(px4::vehicle_status_topic_name(px4::Px4Version::k1_16), "vehicle_status_v1");
  EXPECT_EQ(px4::vehicle_status_topic_name(px4::Px4Version::k1_15), "vehicle_status");

  px4msg::VehicleLandDetected_ land;
  land.timestamp(5);
  land.landed(true);
  land.at_rest(true);
  const auto ld = cdr_bytes<px4msg::VehicleLandDetected_PubSubType>(land);
  ASSERT_EQ(ld.size(), 20u);
  EXPECT_EQ(ld[11], 1);  // landed
  EXPECT_EQ(ld[19], 1);  // at_rest
}

}  // namespace
}  // namespace perch::twin
