#pragma once
// A `perch launch` file and its checks (twin/app/launch_command.cpp runs it): the twin sets to
// start, each with its namespace, episodes, seed, clock, optional policy, extra arguments and
// host; the trainer they stream to; how they discover each other; and the domain and security
// directory they share. One file describes a whole cluster; `perch launch --host H` runs H's part. Parsing is kept
// apart from the process supervision so it can be tested and fuzzed alone (tests/fuzz/fuzz_launch_file.cpp).

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace perch::twin {

/// One twin set of a launch.
struct SetSpec {
  std::string ns;                      ///< namespace, e.g. "twin0"
  int episodes = 1;                    ///< self-driven episodes of its twin, ≥ 1
  std::uint64_t seed = 1;              ///< seed of its first episode
  std::string clock = "lockstep";      ///< lockstep | realtime
  std::string policy;                  ///< weights for a policy participant ("": goal setpoints, no policy)
  std::vector<std::string> twin_args;  ///< extra arguments for `perch twin`
  std::vector<std::string> control_args;
  std::vector<std::string> policy_args;  ///< extra arguments for `perch policy`
  std::string host;                      ///< host that runs the set ("": the only host)
};

/// The trainer the sets stream to (`perch train --source dds`), if the launch has one.
struct TrainerSpec {
  std::string host;               ///< host that runs it ("": the only host)
  std::string config;             ///< training config TOML
  std::vector<std::string> args;  ///< extra arguments for `perch train --source dds`
};

/// How the participants find each other (docs/dds.md "Discovery", twin/dds/dds_discovery.h).
struct DiscoverySpec {
  std::string mode = "loopback";          ///< loopback | multicast | server
  std::vector<std::string> servers;       ///< server mode: "IP[:PORT]" of server id 0, 1, …
  std::vector<std::string> server_hosts;  ///< server mode: the host that runs server id i
};

struct LaunchSpec {
  int domain_id = 0;
  std::string security;  ///< DDS Security directory for every child ("": $PERCH_SECURITY, if set)
  DiscoverySpec discovery;
  std::vector<SetSpec> sets;
  std::optional<TrainerSpec> trainer;
};

/// Launch file:  domain = 17
///               security = "keys/"   (optional: DDS Security directory, relative to the file)
///               [discovery]  mode = "server"  servers = ["10.0.0.1", "10.0.0.2:11812"]
///                            server_hosts = ["ground", "rack"]   (optional, as a whole)
///               [trainer]  host = "ground"  config = "training/configs/default.toml"  args = [...]
///               [[set]]  ns = "twin0"  episodes = 2  seed = 1  clock = "lockstep"  host = "rack"
///                        twin_args = ["--time-limit", "5"]  control_args = [...]
///                        policy = "policy/models/landing_mlp_seed1.pnw"  policy_args = [...]
/// Throws std::invalid_argument naming the file and the bad entry.
[[nodiscard]] LaunchSpec load_launch_file(const std::filesystem::path& file);

/// Throws std::invalid_argument naming the bad value: a domain out of range, a bad or repeated
/// namespace, episodes < 1, an unknown clock, an unknown discovery mode, a bad server address,
/// hosts given for some parts and not others (or with loopback discovery, or servers without
/// server_hosts), discovery servers with DDS Security, and with `check_files` a missing policy or
/// trainer config file (a host checks only its own parts' files).
void validate(const LaunchSpec& spec, bool check_files = true);

/// The part of `spec` that host `host` runs: its sets, the trainer and discovery servers if they
/// are its (namespaces stay unique across hosts: they are the launch file's). "" is every part.
/// Throws std::invalid_argument when no part is that host's (naming the hosts there are).
[[nodiscard]] LaunchSpec for_host(const LaunchSpec& spec, const std::string& host);

}  // namespace perch::twin
