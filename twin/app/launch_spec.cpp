#include "twin/app/launch_spec.h"

#include <algorithm>
#include <stdexcept>

#include <toml++/toml.h>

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

}  // namespace

LaunchSpec load_launch_file(const std::filesystem::path& file) {
  toml::table t;
  try {
    t = toml::parse_file(file.string());
  } catch (const toml::parse_error& e) {
    throw std::invalid_argument("launch file " + file.string() + ": " + std::string(e.description()));
  }
  LaunchSpec spec;
  spec.domain_id = t["domain"].value_or(0);
  if (const auto dir = t["security"].value<std::string>()) {
    const std::filesystem::path p =
        std::filesystem::path(*dir).is_absolute() ? std::filesystem::path(*dir) : file.parent_path() / *dir;
    if (!std::filesystem::is_directory(p)) {
      throw std::invalid_argument("launch file " + file.string() + ": security directory '" + p.string() +
                                  "' does not exist (perch security init)");
    }
    spec.security = std::filesystem::absolute(p).string();
  }
  const toml::array* sets = t["set"].as_array();
  if (sets == nullptr || sets->empty()) throw std::invalid_argument("launch file " + file.string() + ": no [[set]]");
  for (std::size_t i = 0; i < sets->size(); ++i) {
    const toml::table* s = (*sets)[i].as_table();
    const std::string where = "launch file " + file.string() + ": set " + std::to_string(i);
    if (s == nullptr) throw std::invalid_argument(where + " is not a table");
    SetSpec set;
    set.ns = (*s)["ns"].value_or("twin" + std::to_string(i));
    set.episodes = (*s)["episodes"].value_or(1);
    set.seed = (*s)["seed"].value_or<std::int64_t>(1 + 1000 * static_cast<std::int64_t>(i));
    set.clock = (*s)["clock"].value_or(std::string("lockstep"));
    set.policy = (*s)["policy"].value_or(std::string());
    set.twin_args = string_array((*s)["twin_args"], where + ".twin_args");
    set.control_args = string_array((*s)["control_args"], where + ".control_args");
    set.policy_args = string_array((*s)["policy_args"], where + ".policy_args");
    spec.sets.push_back(set);
  }
  return spec;
}

void validate(const LaunchSpec& spec) {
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
    if (!s.policy.empty() && !std::filesystem::is_regular_file(s.policy)) {
      throw std::invalid_argument("launch: set " + s.ns + ": policy weights file '" + s.policy + "' does not exist");
    }
  }
}

}  // namespace perch::twin
