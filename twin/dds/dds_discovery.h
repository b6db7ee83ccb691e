#pragma once
// How perch participants find each other beyond one host (issue 18, docs/dds.md "Discovery"):
//
//   loopback   the default profile (idl/qos_profiles.xml): UDP on 127.0.0.1 and shared memory,
//              discovery through the loopback initial peers. One host, at most 32 participants
//              per domain; nothing reaches the network.
//   multicast  kNetworkProfile: UDP on every interface, standard SPDP multicast discovery
//              (239.255.0.1:7400). Several hosts on one multicast-capable segment, no server;
//              every participant announces itself to every other (N² discovery traffic).
//   server     kNetworkProfile + Fast DDS's Discovery Server: every participant is a CLIENT of
//              the servers of $PERCH_DISCOVERY_SERVERS (`--discovery-server LIST`, launch files'
//              [discovery]), which relay what each needs to know; `perch discovery-server --id i`
//              runs server i. No multicast needed (routed networks, Wi-Fi, clouds), discovery
//              traffic linear in N; a second server is a live backup (clients talk to both, the
//              servers to each other), so either may die.
//
// No shared memory in kNetworkProfile: a twin set killed on one host never holds a lock a
// process on another host (or beside it) needs.

#include <cstdint>
#include <string>
#include <vector>

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

namespace perch::twin {

/// UDP on every interface, no shared memory, multicast discovery (idl/qos_profiles.xml).
inline constexpr const char* kNetworkProfile = "perch_participant_network";
/// The discovery servers every participant of this process (and its children) uses.
inline constexpr const char* kDiscoveryServersEnv = "PERCH_DISCOVERY_SERVERS";
/// Fast DDS's default discovery-server port (as `fastdds discovery` and ROS 2 use).
inline constexpr std::uint16_t kDefaultDiscoveryPort = 11811;

struct DiscoveryServerAddress {
  std::string ip;  ///< IPv4 address, dotted quad
  std::uint16_t port = kDefaultDiscoveryPort;
  int id = 0;  ///< its place in the list: the server's GUID prefix is Fast DDS's default one for this id
};

/// Parses "IP[:PORT],IP[:PORT],…" (',' or ';' between entries, as ROS_DISCOVERY_SERVER): entry i
/// is server id i. Throws std::invalid_argument naming the bad entry (not an IPv4 address, a port
/// out of 1..65535, an empty list, more than 256 servers).
[[nodiscard]] std::vector<DiscoveryServerAddress> parse_discovery_servers(const std::string& list);
/// The same for entries already apart (a launch file's `servers = [...]`); `where` begins the
/// error messages (e.g. "launch: [discovery] servers").
[[nodiscard]] std::vector<DiscoveryServerAddress> parse_discovery_servers(const std::vector<std::string>& entries,
                                                                          const std::string& where);

/// $PERCH_DISCOVERY_SERVERS parsed; empty when unset or empty.
[[nodiscard]] std::vector<DiscoveryServerAddress> discovery_servers_from_env();

/// "IP:PORT,IP:PORT": the list back as text (for logs and children's environment).
[[nodiscard]] std::string to_string(const std::vector<DiscoveryServerAddress>& servers);

/// Makes `qos` a discovery CLIENT of every server in `servers`.
void make_discovery_client(eprosima::fastdds::dds::DomainParticipantQos& qos,
                           const std::vector<DiscoveryServerAddress>& servers);

/// Makes `qos` discovery server `id` of `servers`: it listens on servers[id]'s address and port
/// and connects to the other servers of the list (its backups). Throws std::invalid_argument
/// when `id` is not in the list.
void make_discovery_server(eprosima::fastdds::dds::DomainParticipantQos& qos,
                           const std::vector<DiscoveryServerAddress>& servers, int id);

}  // namespace perch::twin
