#pragma once
// A `perch launch` file and its checks (twin/app/launch_command.cpp runs it): the twin sets to
// start, each with its namespace, episodes, seed, clock, optional policy and extra arguments, and
// the domain and security directory they share. Parsing is kept apart from the process
// supervision so it can be tested and fuzzed alone (tests/fuzz/fuzz_launch_file.cpp).

#include <cstdint>
#include <filesystem>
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
};

struct LaunchSpec {
  int domain_id = 0;
  std::string security;  ///< DDS Security directory for every child ("": $PERCH_SECURITY, if set)
  std::vector<SetSpec> sets;
};

/// Launch file:  domain = 17
///               security = "keys/"   (optional: DDS Security directory, relative to the file)
///               [[set]]  ns = "twin0"  episodes = 2  seed = 1  clock = "lockstep"
///                        twin_args = ["--time-limit", "5"]  control_args = [...]
///                        policy = "policy/models/landing_mlp_seed1.pnw"  policy_args = [...]
/// Throws std::invalid_argument naming the file and the bad entry.
[[nodiscard]] LaunchSpec load_launch_file(const std::filesystem::path& file);

/// Throws std::invalid_argument naming the bad value: a domain out of range, a bad or repeated
/// namespace, episodes < 1, an unknown clock, a missing policy file.
void validate(const LaunchSpec& spec);

}  // namespace perch::twin
