#include "twin/dds/dds_names.h"

#include <stdexcept>

#include <gtest/gtest.h>

namespace perch::twin {
namespace {

TEST(DdsNames, SetTopicsFollowRos2Naming) {
  EXPECT_EQ(set_topic("twin0", kDroneStateTopic), "rt/twin0/perch/drone_state");
  EXPECT_EQ(set_topic("uav_1", kRotorCommandTopic), "rt/uav_1/perch/rotor_command");
  EXPECT_EQ(shared_topic(kEpisodeStepTopic), "rt/perch/episode_step");
}

TEST(DdsNames, BadNamespacesAreRejectedNamingTheValue) {
  for (const char* bad : {"", "Twin0", "0twin", "twin-0", "twin/0", "tw in"}) {
    try {
      validate_namespace(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("'") + bad + "'"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(validate_namespace(std::string(64, 'a')), std::invalid_argument);
  EXPECT_NO_THROW(validate_namespace(std::string(63, 'a')));
}

TEST(DdsNames, DomainIdRange) {
  EXPECT_NO_THROW(validate_domain_id(0));
  EXPECT_NO_THROW(validate_domain_id(232));
  EXPECT_THROW(validate_domain_id(233), std::invalid_argument);
  EXPECT_THROW(validate_domain_id(-1), std::invalid_argument);
}

}  // namespace
}  // namespace perch::twin
