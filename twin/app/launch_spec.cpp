#include "twin/app/launch_spec.h"

#include <algorithm>
#include <limits>
#include <optional>
#include <set>
#include <stdexcept>

#include <toml++/toml.h>

#include "twin/dds/dds_discovery.h"
#include "twin/dds/dds_names.h"

namespace perch::twin {

namespace {

std::vector<std::string> string_array(toml::node_view<const toml::node> node, const std::string& where) {
  std::vector<std::string> out;
  if (!node) return out;
  const toml::array* arr = node.as_array();
  if (arr == nullptr) throw std::invalid_argument(where + " must be an array of strings");
  for (const auto& v : *arr) {
    const auto s = v.value<std::string>();
    if (!s) throw std::invalid_argument(where + " must be an array of strings");
    out.push_back(*s);
  }
  return out;
}

// `key` of the file, an integer in [lo, hi], or `fallback` if absent. Only an integer node: toml++
// converts a float (1e22) to an integer with undefined behaviour when out of range, and any other
// type silently gave the default before.
std::int64_t integer(toml::node_view<const toml::node> node, std::int64_t fallback, std::int64_t lo, std::int64_t hi,
                     const std::string& where) {
  if (!node) return fallback;
  const auto v = node.is_integer() ? node.value<std::int64_t>() : std::nullopt;
  if (!v) throw std::invalid_argument(where + " must be an integer");
  if (*v < lo || *v > hi) {
    throw std::invalid_argument(where + " must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                                std::to_string(*v));
  }
  return *v;
}

std::string text(toml::node_view<const toml::node> node, const std::string& fallback, const std::string& where) {
  if (!node) return fallback;
  const auto v = node.value_exact<std::string>();
  if (!v) throw std::invalid_argument(where + " must be a string");
  return *v;
}

}  // namespace

LaunchSpec load_launch_file(const std::filesystem::path& file) {
  toml::table t;
  try {
    t = toml::parse_file(file.string());
  } catch (const toml::parse_error& e) {
    throw std::invalid_argument("launch file " + file.string() + ": " + std::string(e.description()));
  }
  const toml::table& root = t;
  LaunchSpec spec;
  const std::string in_file = "launch file " + file.string() + ": ";
  spec.domain_id = static_cast<int>(integer(root["domain"], 0, 0, 232, in_file + "domain"));
  if (const std::string dir = text(root["security"], "", in_file + "security"); !dir.empty()) {
    const std::filesystem::path p =
        std::filesystem::path(dir).is_absolute() ? std::filesystem::path(dir) : file.parent_path() / dir;
    if (!std::filesystem::is_directory(p)) {
      throw std::invalid_argument("launch file " + file.string() + ": security directory '" + p.string() +
                                  "' does not exist (perch security init)");
    }
    spec.security = std::filesystem::absolute(p).string();
  }
  const toml::array* sets = root["set"].as_array();
  if (sets == nullptr || sets->empty()) throw std::invalid_argument("launch file " + file.string() + ": no [[set]]");
  for (std::size_t i = 0; i < sets->size(); ++i) {
    const toml::table* s = (*sets)[i].as_table();
    const std::string where = "launch file " + file.string() + ": set " + std::to_string(i);
    if (s == nullptr) throw std::invalid_argument(where + " is not a table");
    SetSpec set;
    set.ns = text((*s)["ns"], "twin" + std::to_string(i), where + ".ns");
    set.episodes = static_cast<int>(integer((*s)["episodes"], 1, 1, 1000000, where + ".episodes"));
    set.seed = static_cast<std::uint64_t>(integer((*s)["seed"], 1 + 1000 * static_cast<std::int64_t>(i), 0,
                                                  std::numeric_limits<std::int64_t>::max(), where + ".seed"));
    set.clock = text((*s)["clock"], "lockstep", where + ".clock");
    set.policy = text((*s)["policy"], "", where + ".policy");
    set.twin_args = string_array((*s)["twin_args"], where + ".twin_args");
    set.control_args = string_array((*s)["control_args"], where + ".control_args");
    set.policy_args = string_array((*s)["policy_args"], where + ".policy_args");
    set.host = text((*s)["host"], "", where + ".host");
    spec.sets.push_back(set);
  }
  if (const toml::table* d = root["discovery"].as_table()) {
    const std::string where = in_file + "discovery.";
    spec.discovery.mode = text((*d)["mode"], "loopback", where + "mode");
    spec.discovery.servers = string_array((*d)["servers"], where + "servers");
    spec.discovery.server_hosts = string_array((*d)["server_hosts"], where + "server_hosts");
  } else if (root["discovery"]) {
    throw std::invalid_argument(in_file + "discovery must be a table");
  }
  if (const toml::table* tr = root["trainer"].as_table()) {
    const std::string where = in_file + "trainer.";
    TrainerSpec trainer;
    trainer.host = text((*tr)["host"], "", where + "host");
    trainer.config = text((*tr)["config"], "", where + "config");
    if (trainer.config.empty()) throw std::invalid_argument(where + "config is missing (a training config TOML)");
    trainer.args = string_array((*tr)["args"], where + "args");
    spec.trainer = trainer;
  } else if (root["trainer"]) {
    throw std::invalid_argument(in_file + "trainer must be a table");
  }
  return spec;
}

void validate(const LaunchSpec& spec, bool check_files) {
  validate_domain_id(spec.domain_id);
  std::vector<std::string> seen;
  for (const auto& s : spec.sets) {
    validate_namespace(s.ns);
    if (std::find(seen.begin(), seen.end(), s.ns) != seen.end()) {
      throw std::invalid_argument("launch: namespace '" + s.ns + "' used by two sets");
    }
    seen.push_back(s.ns);
    if (s.episodes < 1)
      throw std::invalid_argument("launch: set " + s.ns + ": episodes must be >= 1, got " + std::to_string(s.episodes));
    if (s.clock != "lockstep" && s.clock != "realtime") {
      throw std::invalid_argument("launch: set " + s.ns + ": clock must be lockstep or realtime, got '" + s.clock +
                                  "'");
    }
    if (check_files && !s.policy.empty() && !std::filesystem::is_regular_file(s.policy)) {
      throw std::invalid_argument("launch: set " + s.ns + ": policy weights file '" + s.policy + "' does not exist");
    }
  }
  const DiscoverySpec& d = spec.discovery;
  if (d.mode != "loopback" && d.mode != "multicast" && d.mode != "server") {
    throw std::invalid_argument("launch: discovery mode must be loopback, multicast or server, got '" + d.mode + "'");
  }
  if (d.mode == "server") {
    if (d.servers.empty())
      throw std::invalid_argument("launch: discovery mode server needs servers = [\"IP[:PORT]\", …]");
    (void)parse_discovery_servers(d.servers, "launch: [discovery] servers");  // names a bad entry
    if (!d.server_hosts.empty() && d.server_hosts.size() != d.servers.size()) {
      throw std::invalid_argument("launch: discovery server_hosts names " + std::to_string(d.server_hosts.size()) +
                                  " hosts for " + std::to_string(d.servers.size()) + " servers");
    }
  } else if (!d.servers.empty() || !d.server_hosts.empty()) {
    throw std::invalid_argument("launch: discovery servers are for mode server, not '" + d.mode + "'");
  }
  if (d.mode == "server" && !spec.security.empty()) {
    throw std::invalid_argument("launch: discovery mode server with DDS Security (" + spec.security +
                                "): not supported (a discovery server has no security role; docs/dds.md)");
  }
  if (check_files && spec.trainer && !std::filesystem::is_regular_file(spec.trainer->config)) {
    throw std::invalid_argument("launch: trainer config '" + spec.trainer->config + "' does not exist");
  }
  // Hosts: all parts name one, or none does (a part without a host would run on every host).
  std::size_t parts = spec.sets.size(), with_host = 0;
  for (const auto& s : spec.sets) with_host += !s.host.empty();
  if (spec.trainer) {
    ++parts;
    with_host += !spec.trainer->host.empty();
  }
  for (const auto& h : d.server_hosts) {
    ++parts;
    with_host += !h.empty();
  }
  if (with_host != 0 && with_host != parts) {
    throw std::invalid_argument(
        "launch: " + std::to_string(with_host) + " of " + std::to_string(parts) +
        " parts (sets, trainer, discovery servers) name a host: name one for every part, or none");
  }
  if (with_host != 0 && d.mode == "loopback") {
    throw std::invalid_argument(
        "launch: parts on hosts need [discovery] mode = \"multicast\" or \"server\" "
        "(loopback reaches no other host)");
  }
  if (with_host != 0 && d.mode == "server" && d.server_hosts.empty()) {
    throw std::invalid_argument(
        "launch: parts on hosts need [discovery] server_hosts = [...], the host of each server");
  }
}

LaunchSpec for_host(const LaunchSpec& spec, const std::string& host) {
  if (host.empty()) return spec;
  LaunchSpec mine = spec;
  mine.sets.clear();
  std::set<std::string> hosts;
  for (const auto& s : spec.sets) {
    hosts.insert(s.host);
    if (s.host == host) mine.sets.push_back(s);
  }
  if (spec.trainer) {
    hosts.insert(spec.trainer->host);
    if (spec.trainer->host != host) mine.trainer.reset();
  }
  for (const auto& h : spec.discovery.server_hosts) hosts.insert(h);
  if (hosts.count(host) == 0) {
    std::string names;
    for (const auto& h : hosts) names += (names.empty() ? "" : ", ") + (h.empty() ? std::string("(none)") : h);
    throw std::invalid_argument("launch: no part of the launch file is for host '" + host + "' (hosts: " + names + ")");
  }
  return mine;
}

}  // namespace perch::twin
