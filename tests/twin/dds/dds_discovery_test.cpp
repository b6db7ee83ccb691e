// Discovery beyond one host (twin/dds/dds_discovery.h): the server list as users write it, bad
// entries refused naming them, and the participant QoS a client and a server get (Fast DDS's
// default GUID prefix per server id, the listening locator, the backups). The servers at work
// across network namespaces: tests/cluster/cluster_test.sh.
#include "twin/dds/dds_discovery.h"

#include <stdexcept>
#include <string>

#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastrtps/utils/IPLocator.h>
#include <gtest/gtest.h>

namespace perch::twin {
namespace {

namespace rtps = eprosima::fastrtps::rtps;

std::string error_of(const std::string& list) {
  try {
    (void)parse_discovery_servers(list);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(DdsDiscovery, ServerListsParseWithIdsInOrderAndTheDefaultPort) {
  const auto s = parse_discovery_servers("10.0.0.1;10.0.0.2:11812,");  // ';' or ',', a trailing one ignored
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].ip, "10.0.0.1");
  EXPECT_EQ(s[0].port, kDefaultDiscoveryPort);
  EXPECT_EQ(s[0].id, 0);
  EXPECT_EQ(s[1].ip, "10.0.0.2");
  EXPECT_EQ(s[1].port, 11812);
  EXPECT_EQ(s[1].id, 1);
  EXPECT_EQ(to_string(s), "10.0.0.1:11811,10.0.0.2:11812");
}

TEST(DdsDiscovery, BadEntriesAreRefusedNamingThem) {
  EXPECT_NE(error_of("").find("entry 0 '' is empty"), std::string::npos);
  EXPECT_NE(error_of("10.0.0.1,,10.0.0.2").find("entry 1 '' is empty"), std::string::npos);
  EXPECT_NE(error_of("drone.local").find("entry 0 'drone.local' is not an IPv4 address"), std::string::npos);
  EXPECT_NE(error_of("10.0.0.1:0").find("'10.0.0.1:0' has a port outside 1..65535"), std::string::npos);
  EXPECT_NE(error_of("10.0.0.1:70000").find("has a port outside"), std::string::npos);
  EXPECT_NE(error_of("10.0.0.1:12ab").find("has a port outside"), std::string::npos);
  EXPECT_NE(error_of("10.0.0.1:").find("has a port outside"), std::string::npos);
}

TEST(DdsDiscovery, AClientKnowsEveryServerByItsDefaultPrefix) {
  eprosima::fastdds::dds::DomainParticipantQos qos;
  make_discovery_client(qos, parse_discovery_servers("10.0.0.1,10.0.0.2:11812"));
  const auto& d = qos.wire_protocol().builtin.discovery_config;
  EXPECT_EQ(d.discoveryProtocol, rtps::DiscoveryProtocol_t::CLIENT);
  ASSERT_EQ(d.m_DiscoveryServers.size(), 2u);
  rtps::GuidPrefix_t second;
  ASSERT_TRUE(rtps::get_server_client_default_guidPrefix(1, second));
  const auto& s1 = *std::next(d.m_DiscoveryServers.begin());
  EXPECT_EQ(s1.guidPrefix, second);
  ASSERT_EQ(s1.metatrafficUnicastLocatorList.size(), 1u);
  const rtps::Locator_t& l = *s1.metatrafficUnicastLocatorList.begin();
  EXPECT_EQ(rtps::IPLocator::ip_to_string(l), "10.0.0.2");
  EXPECT_EQ(l.port, 11812u);
}

TEST(DdsDiscovery, AServerListensOnItsEntryAndBacksUpTheOthers) {
  eprosima::fastdds::dds::DomainParticipantQos qos;
  const auto servers = parse_discovery_servers("10.0.0.1,10.0.0.2");
  make_discovery_server(qos, servers, 1);
  const auto& w = qos.wire_protocol();
  EXPECT_EQ(w.builtin.discovery_config.discoveryProtocol, rtps::DiscoveryProtocol_t::SERVER);
  rtps::GuidPrefix_t own, other;
  ASSERT_TRUE(rtps::get_server_client_default_guidPrefix(1, own));
  ASSERT_TRUE(rtps::get_server_client_default_guidPrefix(0, other));
  EXPECT_EQ(w.prefix, own);
  ASSERT_EQ(w.builtin.metatrafficUnicastLocatorList.size(), 1u);
  EXPECT_EQ(rtps::IPLocator::ip_to_string(*w.builtin.metatrafficUnicastLocatorList.begin()), "10.0.0.2");
  ASSERT_EQ(w.builtin.discovery_config.m_DiscoveryServers.size(), 1u);  // the other one, its backup
  EXPECT_EQ(w.builtin.discovery_config.m_DiscoveryServers.begin()->guidPrefix, other);
  try {
    make_discovery_server(qos, servers, 2);
    ADD_FAILURE() << "server id 2 of 2 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("id 2 is not in the list '10.0.0.1:11811,10.0.0.2:11811' (ids 0..1)"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace perch::twin
