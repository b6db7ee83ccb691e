// The role and protection tables against the topics perch's participants really use
// (twin/dds/dds_names.h, twin/px4/px4_bridge.h), and the two documents made from them.
#include "twin/security/security_policy.h"

#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <tinyxml2.h>

#include "twin/dds/dds_names.h"
#include "twin/px4/px4_bridge.h"

namespace perch::twin::security {
namespace {

bool may(const std::vector<std::string>& patterns, const std::string& topic) {
  for (const std::string& p : patterns) {
    if (topic_matches(p, topic)) return true;
  }
  return false;
}

std::vector<std::string> publishers_of(const std::string& topic) {
  std::vector<std::string> out;
  for (const Role& r : roles()) {
    if (may(r.publish, topic)) out.push_back(r.name);
  }
  return out;
}

using Names = std::vector<std::string>;

TEST(SecurityPolicy, OnlyThePolicyMayCommandTheVehicleAndOnlyTheBridgePx4) {
  EXPECT_EQ(publishers_of(set_topic("twin0", kPositionSetpointTopic)), Names{"policy"});
  EXPECT_EQ(publishers_of(set_topic("uav_1", kRotorCommandTopic)), Names{"control"});
  EXPECT_EQ(publishers_of(shared_topic(kPolicyWeightsTopic)), Names{"trainer"});
  for (const std::string ns : {"", "px4_1"}) {
    EXPECT_EQ(publishers_of(px4_topic(ns, "in", "trajectory_setpoint")), Names{"bridge"}) << ns;
    EXPECT_EQ(publishers_of(px4_topic(ns, "in", "vehicle_command")), Names{"bridge"}) << ns;
    EXPECT_EQ(publishers_of(px4_topic(ns, "out", "vehicle_odometry")), Names{"px4-sim"}) << ns;
  }
  EXPECT_TRUE(role("viewer").publish.empty());
  EXPECT_EQ(publishers_of(shared_topic(kEpisodeStepTopic)), Names{"twin"});
  EXPECT_EQ(publishers_of(set_topic("twin0", kDroneStateTopic)), (Names{"twin", "bridge"}));
}

// What each participant creates (the endpoints of twin/participants, twin/px4, twin/trainer and
// `perch demo`/`perch view`) is allowed by its role; a missing pattern would make the secure
// participant fail to create that reader or writer.
TEST(SecurityPolicy, EveryEndpointOfEveryParticipantIsPermittedForItsRole) {
  const std::string ns = "twin3";
  const auto set = [&](std::string_view name) { return set_topic(ns, name); };
  struct Uses {
    const char* role;
    std::vector<std::string> publish, subscribe;
  };
  const std::vector<Uses> uses = {
      {"twin",
       {set(kDroneStateTopic), set(kObservedStateTopic), set(kLandingGoalTopic), shared_topic(kEpisodeStepTopic),
        shared_topic(kEpisodeEventTopic)},
       {set(kRotorCommandTopic), set(kTwinControlTopic)}},
      {"control",
       {set(kRotorCommandTopic)},
       {set(kDroneStateTopic), set(kLandingGoalTopic), set(kPositionSetpointTopic)}},
      {"policy",
       {set(kPositionSetpointTopic)},
       {set(kObservedStateTopic), set(kLandingGoalTopic), shared_topic(kPolicyWeightsTopic)}},
      {"trainer",
       {shared_topic(kPolicyWeightsTopic)},
       {shared_topic(kEpisodeStepTopic), shared_topic(kEpisodeEventTopic)}},
      {"bridge",
       {set(kDroneStateTopic), set(kObservedStateTopic), set(kLandingGoalTopic),
        px4_topic("", "in", "trajectory_setpoint"), px4_topic("", "in", "offboard_control_mode"),
        px4_topic("", "in", "vehicle_command")},
       {set(kPositionSetpointTopic), px4_topic("", "out", "vehicle_odometry"), px4_topic("", "out", "vehicle_status"),
        px4_topic("", "out", "vehicle_status_v1"), px4_topic("", "out", "vehicle_land_detected")}},
      {"viewer",
       {},
       {set(kDroneStateTopic), set(kLandingGoalTopic), shared_topic(kEpisodeStepTopic),
        shared_topic(kEpisodeEventTopic)}},
      {"px4-sim",
       {px4_topic("", "out", "vehicle_odometry"), px4_topic("", "out", "vehicle_status"),
        px4_topic("", "out", "vehicle_land_detected")},
       {px4_topic("", "in", "trajectory_setpoint"), px4_topic("", "in", "offboard_control_mode"),
        px4_topic("", "in", "vehicle_command")}},
  };
  for (const Uses& u : uses) {
    const Role& r = role(u.role);
    for (const std::string& t : u.publish) EXPECT_TRUE(may(r.publish, t)) << u.role << " publishes " << t;
    for (const std::string& t : u.subscribe) EXPECT_TRUE(may(r.subscribe, t)) << u.role << " subscribes " << t;
  }
  // And nothing beyond: the control role cannot write setpoints, the policy cannot write rotors.
  EXPECT_FALSE(may(role("control").publish, set(kPositionSetpointTopic)));
  EXPECT_FALSE(may(role("policy").publish, set(kRotorCommandTopic)));
  EXPECT_FALSE(may(role("policy").publish, px4_topic("", "in", "trajectory_setpoint")));
  EXPECT_FALSE(may(role("trainer").subscribe, set(kDroneStateTopic)));
}

TEST(SecurityPolicy, CommandsAreEncryptedAndTelemetryHasSignedSubmessages) {
  for (const std::string& t : {set_topic("twin0", kPositionSetpointTopic), set_topic("twin0", kRotorCommandTopic),
                               px4_topic("", "in", "trajectory_setpoint"), shared_topic(kPolicyWeightsTopic)}) {
    EXPECT_EQ(protection_of(t).metadata, Protection::kEncrypt) << t;
    EXPECT_EQ(protection_of(t).data, Protection::kEncrypt) << t;
  }
  for (const std::string& t : {set_topic("twin0", kDroneStateTopic), px4_topic("x", "out", "vehicle_odometry"),
                               shared_topic(kEpisodeStepTopic)}) {
    EXPECT_EQ(protection_of(t).metadata, Protection::kSign) << t;
    EXPECT_EQ(protection_of(t).pattern, "*") << t;
  }
}

TEST(SecurityPolicy, TheGovernanceDocumentListsTheRulesInOrderAndAdmitsNoUnauthenticatedParticipant) {
  tinyxml2::XMLDocument doc;
  const std::string xml = governance_xml();
  ASSERT_EQ(doc.Parse(xml.c_str()), tinyxml2::XML_SUCCESS);
  const auto* rule = doc.RootElement()->FirstChildElement("domain_access_rules")->FirstChildElement("domain_rule");
  ASSERT_NE(rule, nullptr);
  EXPECT_STREQ(rule->FirstChildElement("allow_unauthenticated_participants")->GetText(), "false");
  EXPECT_STREQ(rule->FirstChildElement("discovery_protection_kind")->GetText(), "ENCRYPT");
  std::vector<std::string> patterns;
  for (const auto* t = rule->FirstChildElement("topic_access_rules")->FirstChildElement("topic_rule"); t != nullptr;
       t = t->NextSiblingElement("topic_rule")) {
    patterns.push_back(t->FirstChildElement("topic_expression")->GetText());
    EXPECT_STREQ(t->FirstChildElement("enable_write_access_control")->GetText(), "true");
  }
  ASSERT_EQ(patterns.size(), topic_protections().size());
  EXPECT_EQ(patterns.back(), "*");  // the catch-all last: first match wins
}

TEST(SecurityPolicy, APermissionsDocumentReadsBackAsWritten) {
  const Role& r = role("bridge");
  const std::string xml = permissions_xml(r, "CN=perch bridge,O=perch", {"2026-01-01T00:00:00", "2027-01-01T00:00:00"});
  const std::vector<Grant> grants = parse_permissions(xml, "test");
  ASSERT_EQ(grants.size(), 1u);
  EXPECT_EQ(grants[0].subject, "CN=perch bridge,O=perch");
  EXPECT_EQ(grants[0].validity.not_after, "2027-01-01T00:00:00");
  EXPECT_EQ(grants[0].publish, r.publish);
  EXPECT_EQ(grants[0].subscribe, r.subscribe);
  EXPECT_EQ(grants[0].default_rule, "DENY");
}

TEST(SecurityPolicy, BadInputIsRefusedNamingIt) {
  EXPECT_THROW((void)role("pilot"), std::invalid_argument);
  try {
    (void)parse_permissions("<dds><permissions></permissions></dds>", "'perm.p7s'");
    FAIL() << "a document without a grant was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'perm.p7s'"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)parse_permissions("not xml <", "x"), std::runtime_error);
}

}  // namespace
}  // namespace perch::twin::security
