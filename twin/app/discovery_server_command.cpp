// `perch discovery-server --id I`: server I of the Fast DDS discovery servers listed in
// --discovery-server / $PERCH_DISCOVERY_SERVERS (twin/dds/dds_discovery.h, docs/dds.md
// "Discovery"). It listens on its entry's address and port, connects to the other servers of the
// list (live backups of each other), logs every participant it learns of or loses, and runs until
// SIGINT/SIGTERM.
#include <atomic>
#include <cstdio>
#include <memory>
#include <string>

#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include "twin/app/command.h"
#include "twin/dds/dds_discovery.h"
#include "twin/dds/dds_participant.h"
#include "twin/dds/dds_waiter.h"

namespace perch::twin {
namespace {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;

// Fast DDS's discovery thread calls it: it only logs and counts.
class DiscoveryLog : public dds::DomainParticipantListener {
 public:
  explicit DiscoveryLog(int id) : id_(id) {}
  void on_participant_discovery(dds::DomainParticipant*, ParticipantDiscoveryInfo&& info) override {
    const std::string name = info.info.m_participantName.to_string();
    switch (info.status) {
      case ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT:
        spdlog::info("discovery-server {}: + {} ({} known)", id_, name, ++known_);
        break;
      case ParticipantDiscoveryInfo::REMOVED_PARTICIPANT:
      case ParticipantDiscoveryInfo::DROPPED_PARTICIPANT:
        spdlog::info("discovery-server {}: - {} ({}; {} known)", id_, name,
                     info.status == ParticipantDiscoveryInfo::REMOVED_PARTICIPANT ? "left" : "lease expired", --known_);
        break;
      default: break;
    }
  }

 private:
  int id_;
  std::atomic<int> known_{0};
};

}  // namespace

CommandRun discovery_server_command(CLI::App& sub) {
  auto id = std::make_shared<int>(0);
  auto domain = std::make_shared<int>(0);
  sub.add_option("--id", *id, "Which server of the list this is (its entry, from 0)")->capture_default_str();
  sub.add_option("--domain", *domain, "DDS domain id, 0..232")->capture_default_str();
  add_dds_options(sub, /*security=*/false);  // a server has no security role (docs/security.md)
  sub.footer(
      "Example, two servers (live backups of each other) and every participant their client:\n"
      "  host A: perch discovery-server --id 0 --discovery-server 10.0.0.1,10.0.0.2\n"
      "  host B: perch discovery-server --id 1 --discovery-server 10.0.0.1,10.0.0.2\n"
      "  any host: PERCH_DISCOVERY_SERVERS=10.0.0.1,10.0.0.2 perch twin ...\n"
      "Not with DDS Security (a server has no role of docs/security.md; it is refused).");
  return [id, domain] {
    const auto servers = discovery_servers_from_env();
    if (servers.empty()) {
      throw std::invalid_argument("discovery-server: no server list (--discovery-server IP[:PORT],… or $" +
                                  std::string(kDiscoveryServersEnv) + ")");
    }
    ShutdownSignal shutdown;  // before the participant: its threads inherit the blocked signals
    DiscoveryLog log(*id);
    DdsParticipantOptions o;
    o.domain_id = *domain;
    o.name = "perch_discovery_server_" + std::to_string(*id);
    o.discovery_server_id = *id;
    o.listener = &log;
    DdsParticipant participant(o);  // refuses an --id outside the list, naming it (make_discovery_server)
    const DiscoveryServerAddress& me = servers[static_cast<std::size_t>(*id)];
    spdlog::info("discovery-server {}: listening on {}:{}, domain {}, {} other server(s){}", *id, me.ip, me.port,
                 *domain, servers.size() - 1, servers.size() > 1 ? " (" + to_string(servers) + ")" : "");
    std::fflush(stdout);
    DdsWaiter waiter;
    waiter.attach(shutdown.condition());
    while (!shutdown.requested()) (void)waiter.wait(std::chrono::seconds(1));
    spdlog::info("discovery-server {}: stopping", *id);
    return 0;
  };
}

}  // namespace perch::twin
