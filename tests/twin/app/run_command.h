#pragma once
// Runs a shell command for the CLI tests and collects its stdout and stderr.
#include <cstdio>
#include <string>

namespace perch::testing {

/// Runs `cmd` with stderr joined to stdout into `output`; returns pclose's status (0 = exit 0).
inline int run_command(const std::string& cmd, std::string& output) {
  output.clear();
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return -1;
  char buf[512];
  while (fgets(buf, sizeof buf, p)) output += buf;
  return pclose(p);
}

}  // namespace perch::testing
