// perch: one executable, one subcommand per participant or tool (`perch --help` lists them).
#include <algorithm>
#include <cstdio>
#include <exception>

#include <CLI/CLI.hpp>

#include "twin/command_registry.h"

namespace perch::cli {
std::vector<CommandEntry>& command_registry() {
  static std::vector<CommandEntry> registry;
  return registry;
}
int& command_exit_code() {
  static int code = 0;
  return code;
}
}  // namespace perch::cli

int main(int argc, char** argv) {
  CLI::App app{"perch — learn to land a quadcopter on an inclined camera, and fly it over DDS"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "perch 0.1.0");
  auto& registry = perch::cli::command_registry();
  std::sort(registry.begin(), registry.end(),
            [](const auto& a, const auto& b) { return a.name < b.name; });
  for (auto& entry : registry) {
    CLI::App* sub = app.add_subcommand(entry.name, entry.description);
    entry.setup(*sub);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "perch: error: %s\n", e.what());
    return 1;
  }
  return perch::cli::command_exit_code();
}
