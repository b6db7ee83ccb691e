#pragma once
// Cross-process helpers: start `perch` subcommands as children (killed when the test ends, also
// on failure) on this test run's random DDS domain.
#include <memory>
#include <string>
#include <vector>

#include "tests/twin/dds/dds_test_support.h"
#include "twin/app/child_process.h"

namespace perch::twin::test {

inline std::string perch_binary() { return std::string(PERCH_BINARY_DIR) + "/perch"; }

/// `perch <args...> --domain <test domain>`.
inline std::unique_ptr<ChildProcess> start_perch(std::vector<std::string> args) {
  args.insert(args.begin(), perch_binary());
  args.push_back("--domain");
  args.push_back(std::to_string(test_domain_id()));
  return std::make_unique<ChildProcess>(std::move(args));
}

}  // namespace perch::twin::test
