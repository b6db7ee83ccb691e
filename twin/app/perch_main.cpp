// perch: one executable, one subcommand per participant or tool (`perch --help` lists them).
#include <algorithm>
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "twin/app/command_registry.h"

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

namespace {

// `perch train --source dds ...` runs `perch train-dds ...` (twin/app/train_dds_command.cpp: the
// trainer fed by twin sets over DDS lives in twin/ so that training/ stays DDS-free); `--source
// local`, the default, the in-process trainer (twin/app/train_command.cpp). The option is taken out
// here, before parsing; the other arguments go to the chosen trainer unchanged.
std::vector<std::string> route_train_source(std::vector<std::string> args) {
  if (args.size() < 2 || args[1] != "train") return args;
  for (std::size_t i = 2; i < args.size(); ++i) {
    std::string source;
    std::size_t n = 0;
    if (args[i] == "--source") {
      if (i + 1 >= args.size()) throw std::invalid_argument("train: --source needs a value: local or dds");
      source = args[i + 1];
      n = 2;
    } else if (args[i].rfind("--source=", 0) == 0) {
      source = args[i].substr(9);
      n = 1;
    } else {
      continue;
    }
    if (source != "local" && source != "dds") {
      throw std::invalid_argument("train: --source must be local or dds, got '" + source + "'");
    }
    args.erase(args.begin() + static_cast<std::ptrdiff_t>(i), args.begin() + static_cast<std::ptrdiff_t>(i + n));
    if (source == "dds") args[1] = "train-dds";
    return args;
  }
  return args;
}

}  // namespace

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
    // Shown in `perch train --help`; route_train_source() consumes the option before parsing.
    if (entry.name == "train") {
      static std::string source = "local";
      sub->add_option("--source", source,
                      "Where episodes come from: local (in-process rollouts, the default) or dds (twin sets "
                      "streaming over DDS: runs `perch train-dds`, whose options then apply; see "
                      "`perch train --source dds --help`)")
          ->check(CLI::IsMember({"local", "dds"}))
          ->capture_default_str();
    }
  }
  try {
    std::vector<std::string> args = route_train_source(std::vector<std::string>(argv, argv + argc));
    std::vector<char*> routed;
    for (auto& a : args) routed.push_back(a.data());
    app.parse(static_cast<int>(routed.size()), routed.data());
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "perch: error: %s\n", e.what());
    return 1;
  }
  return perch::cli::command_exit_code();
}
