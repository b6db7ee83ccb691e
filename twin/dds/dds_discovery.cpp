#include "twin/dds/dds_discovery.h"

#include <arpa/inet.h>

#include <cstdlib>
#include <stdexcept>

#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/common/Locator.h>
#include <fastrtps/utils/IPLocator.h>

namespace perch::twin {

namespace rtps = eprosima::fastrtps::rtps;

namespace {

constexpr int kMaxServers = 256;  // Fast DDS's default prefixes carry the id in one byte

rtps::Locator_t locator_of(const DiscoveryServerAddress& s) {
  rtps::Locator_t l;
  l.kind = LOCATOR_KIND_UDPv4;
  rtps::IPLocator::setIPv4(l, s.ip);
  l.port = s.port;
  return l;
}

rtps::RemoteServerAttributes remote_of(const DiscoveryServerAddress& s) {
  rtps::RemoteServerAttributes r;
  if (!rtps::get_server_client_default_guidPrefix(s.id, r.guidPrefix)) {
    throw std::invalid_argument("discovery server id " + std::to_string(s.id) + " has no default GUID prefix");
  }
  r.metatrafficUnicastLocatorList.push_back(locator_of(s));
  return r;
}

}  // namespace

std::vector<DiscoveryServerAddress> parse_discovery_servers(const std::string& list) {
  std::vector<std::string> entries;
  for (std::size_t start = 0;;) {
    const std::size_t end = list.find_first_of(",;", start);
    entries.push_back(list.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  if (entries.size() > 1 && entries.back().empty()) entries.pop_back();  // a trailing separator
  return parse_discovery_servers(entries, "discovery servers '" + list + "'");
}

std::vector<DiscoveryServerAddress> parse_discovery_servers(const std::vector<std::string>& entries,
                                                            const std::string& where) {
  std::vector<DiscoveryServerAddress> out;
  for (const std::string& entry : entries) {
    const auto bad = [&](const std::string& why) {
      throw std::invalid_argument(where + ": entry " + std::to_string(out.size()) + " '" + entry + "' " + why +
                                  " (expected IPv4[:PORT], entries separated by ',' or ';')");
    };
    if (static_cast<int>(out.size()) == kMaxServers) bad("is past the " + std::to_string(kMaxServers) + "th");
    DiscoveryServerAddress s;
    s.id = static_cast<int>(out.size());
    const std::size_t colon = entry.find(':');
    s.ip = entry.substr(0, colon);
    in_addr probe{};
    if (entry.empty()) bad("is empty");
    if (::inet_pton(AF_INET, s.ip.c_str(), &probe) != 1) bad("is not an IPv4 address");
    if (colon != std::string::npos) {
      const std::string port = entry.substr(colon + 1);
      char* rest = nullptr;
      const long p = port.empty() ? 0 : std::strtol(port.c_str(), &rest, 10);
      if (port.empty() || *rest != '\0' || p < 1 || p > 65535) bad("has a port outside 1..65535");
      s.port = static_cast<std::uint16_t>(p);
    }
    out.push_back(s);
  }
  return out;
}

std::vector<DiscoveryServerAddress> discovery_servers_from_env() {
  const char* env = std::getenv(kDiscoveryServersEnv);
  if (env == nullptr || *env == '\0') return {};
  try {
    return parse_discovery_servers(env);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("$") + kDiscoveryServersEnv + ": " + e.what());
  }
}

std::string to_string(const std::vector<DiscoveryServerAddress>& servers) {
  std::string out;
  for (const auto& s : servers) out += (out.empty() ? "" : ",") + s.ip + ":" + std::to_string(s.port);
  return out;
}

void make_discovery_client(eprosima::fastdds::dds::DomainParticipantQos& qos,
                           const std::vector<DiscoveryServerAddress>& servers) {
  auto& d = qos.wire_protocol().builtin.discovery_config;
  d.discoveryProtocol = rtps::DiscoveryProtocol_t::CLIENT;
  d.m_DiscoveryServers.clear();
  for (const auto& s : servers) d.m_DiscoveryServers.push_back(remote_of(s));
  qos.wire_protocol().builtin.initialPeersList.clear();  // the servers are the peers
}

void make_discovery_server(eprosima::fastdds::dds::DomainParticipantQos& qos,
                           const std::vector<DiscoveryServerAddress>& servers, int id) {
  if (id < 0 || id >= static_cast<int>(servers.size())) {
    throw std::invalid_argument("discovery server id " + std::to_string(id) + " is not in the list '" +
                                to_string(servers) + "' (ids 0.." + std::to_string(servers.size() - 1) + ")");
  }
  auto& w = qos.wire_protocol();
  w.builtin.discovery_config.discoveryProtocol = rtps::DiscoveryProtocol_t::SERVER;
  if (!rtps::get_server_client_default_guidPrefix(id, w.prefix)) {
    throw std::invalid_argument("discovery server id " + std::to_string(id) + " has no default GUID prefix");
  }
  w.builtin.metatrafficUnicastLocatorList.clear();
  w.builtin.metatrafficUnicastLocatorList.push_back(locator_of(servers[static_cast<std::size_t>(id)]));
  w.builtin.discovery_config.m_DiscoveryServers.clear();
  for (const auto& s : servers) {
    if (s.id != id) w.builtin.discovery_config.m_DiscoveryServers.push_back(remote_of(s));
  }
  w.builtin.initialPeersList.clear();
}

}  // namespace perch::twin
