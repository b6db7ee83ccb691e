// Proves the fastddsgen path: the generated DroneState_ type serializes and deserializes through
// its PubSubType exactly, and carries ROS 2's type name.
#include <gtest/gtest.h>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "perch_msgs/DroneState.h"
#include "perch_msgs/DroneStatePubSubTypes.h"

namespace {

TEST(DroneStateIdl, TypeNameFollowsRos2Convention) {
  perch_msgs::msg::dds_::DroneState_PubSubType type;
  EXPECT_STREQ(type.getName(), "perch_msgs::msg::dds_::DroneState_");
}

TEST(DroneStateIdl, SerializeRoundTripIsExact) {
  perch_msgs::msg::dds_::DroneState_ in;
  in.episode_id(7);
  in.step(123456789ULL);
  in.time_s(2.468);
  in.p_WB_W({0.1, -2.0, 1.5});
  in.q_WB({0.9238795325112867, 0.3826834323650898, 0.0, 0.0});
  in.v_WB_W({-0.25, 0.5, 1e-9});
  in.w_WB_B({3.0, -4.0, 5.0});
  in.rotor_speed_radps({400.0, 401.5, 399.25, 400.125});
  in.in_contact(true);

  perch_msgs::msg::dds_::DroneState_PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&in)());
  ASSERT_TRUE(type.serialize(&in, &payload));
  perch_msgs::msg::dds_::DroneState_ out;
  ASSERT_TRUE(type.deserialize(&payload, &out));
  EXPECT_EQ(out, in);
  EXPECT_EQ(out.rotor_speed_radps().size(), 4u);
  EXPECT_DOUBLE_EQ(out.q_WB()[1], 0.3826834323650898);
}

}  // namespace
