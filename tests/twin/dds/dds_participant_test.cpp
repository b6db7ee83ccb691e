// DdsParticipant: a participant created disabled (DdsParticipantOptions::enabled = false) takes no
// part in discovery until enable(), then matches and receives like any other; and creating one
// leaves the next default participant enabled (the factory's autoenable is set per creation).
#include "twin/dds/dds_participant.h"

#include <chrono>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include "perch_msgs/LandingGoalPubSubTypes.h"
#include "tests/twin/dds/dds_test_support.h"
#include "twin/dds/dds_endpoint.h"
#include "twin/dds/dds_names.h"

namespace perch::twin {
namespace {

using namespace std::chrono_literals;
using GoalType = perch_msgs::msg::dds_::LandingGoal_PubSubType;
const std::string kTopic = set_topic("dds_participant_test", kLandingGoalTopic);

TEST(DdsParticipant, ADisabledParticipantJoinsOnlyWhenEnabled) {
  DdsParticipant writer_side({test::test_domain_id(), "test_writer"});
  DdsWriter<GoalType> writer(writer_side, kTopic, "latched_writer");
  perch_msgs::msg::dds_::LandingGoal_ goal;
  goal.episode_id(7);
  ASSERT_TRUE(writer.write(goal));  // latched: a reader that joins later still gets it

  DdsParticipantOptions o{test::test_domain_id(), "test_late_reader"};
  o.enabled = false;
  DdsParticipant reader_side(o);
  EXPECT_FALSE(reader_side.enabled());
  DdsReader<GoalType> reader(reader_side, kTopic, "latched_reader");
  // Disabled: discovery has not started, so nothing matches however long we wait.
  std::this_thread::sleep_for(1500ms);
  EXPECT_EQ(reader.matched_writers(), 0);
  EXPECT_EQ(writer.matched_readers(), 0);

  reader_side.enable();
  reader_side.enable();  // a no-op the second time
  EXPECT_TRUE(reader_side.enabled());
  ASSERT_TRUE(test::eventually([&] { return reader.matched_writers() == 1; }, 10s));
  perch_msgs::msg::dds_::LandingGoal_ got;
  ASSERT_TRUE(test::eventually([&] { return reader.take(got) == TakeResult::kSample; }, 10s));
  EXPECT_EQ(got.episode_id(), 7u);

  // The factory's autoenable was set for that one creation only: the factory is as it was, and a
  // default participant made after it is enabled and matches at once.
  eprosima::fastdds::dds::DomainParticipantFactoryQos factory_qos;
  eprosima::fastdds::dds::DomainParticipantFactory::get_instance()->get_qos(factory_qos);
  EXPECT_TRUE(factory_qos.entity_factory().autoenable_created_entities);
  DdsParticipant next({test::test_domain_id(), "test_next"});
  EXPECT_TRUE(next.enabled());
  DdsReader<GoalType> next_reader(next, kTopic, "latched_reader");
  EXPECT_TRUE(test::eventually([&] { return next_reader.matched_writers() == 1; }, 10s));
}

}  // namespace
}  // namespace perch::twin
