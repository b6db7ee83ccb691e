#pragma once
// Subcommands of the `perch` executable. Each lives in its folder as `<name>_command.cpp`, is
// compiled straight into the executable (never into an algorithm library), and registers itself:
//
//   static perch::cli::CommandRegistrar reg{"drop", "Scripted touchdown in the twin", &setup};
//
// where `setup(CLI::App& sub)` adds the options and the callback. Static registration is safe here
// because the command objects are linked into the executable directly, not from a static library.

#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace perch::cli {

using CommandSetup = std::function<void(CLI::App& sub)>;

struct CommandEntry {
  std::string name;
  std::string description;
  CommandSetup setup;
};

/// All registered commands, sorted by name when the executable starts.
std::vector<CommandEntry>& command_registry();

struct CommandRegistrar {
  CommandRegistrar(std::string name, std::string description, CommandSetup setup) {
    command_registry().push_back({std::move(name), std::move(description), std::move(setup)});
  }
};

/// Exit code a command sets for `main` to return (0 by default).
int& command_exit_code();

}  // namespace perch::cli
