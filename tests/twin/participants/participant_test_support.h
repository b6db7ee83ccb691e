#pragma once
// Cross-process helpers: start `perch` subcommands as children (killed when the test ends, also
// on failure) on this test run's random DDS domain.
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "tests/twin/dds/dds_test_support.h"
#include "twin/app/child_process.h"
#include "twin/dds/episode_stream.h"

namespace perch::twin::test {

inline std::string perch_binary() { return std::string(PERCH_BINARY_DIR) + "/perch"; }

/// `perch <args...> --domain <test domain>`.
inline std::unique_ptr<ChildProcess> start_perch(std::vector<std::string> args) {
  args.insert(args.begin(), perch_binary());
  args.push_back("--domain");
  args.push_back(std::to_string(test_domain_id()));
  return std::make_unique<ChildProcess>(std::move(args));
}

/// `v` as a command-line argument that parses back to the same double.
inline std::string exact(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

/// The episodes `collector` receives until one has come, `twin` has exited or `timeout` has
/// passed, and then for half a second more (none lost to a twin that ends right after its last).
inline std::vector<CollectedEpisode> collect_first_episodes(EpisodeCollector& collector, ChildProcess& twin,
                                                            std::chrono::seconds timeout) {
  using namespace std::chrono_literals;
  std::vector<CollectedEpisode> episodes;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (episodes.empty() && std::chrono::steady_clock::now() < deadline && !twin.poll()) {
    for (auto& e : collector.poll(100ms)) episodes.push_back(std::move(e));
  }
  for (auto& e : collector.poll(500ms)) episodes.push_back(std::move(e));
  return episodes;
}

}  // namespace perch::twin::test
