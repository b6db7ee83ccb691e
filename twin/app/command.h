#pragma once
// The subcommands of the `perch` executable. Each lives in twin/app/<name>_command.cpp and is one
// function: it adds its options to `sub` and returns what runs the command once the command line
// parsed, which returns the process's exit code (0 success; each command's --help lists its
// others). perch_main.cpp holds the table of commands, in the order `perch --help` shows them.

#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace perch::twin {

using CommandRun = std::function<int()>;
using CommandSetup = CommandRun (*)(CLI::App& sub);

// Learning and evaluation
CommandRun train_command(CLI::App& sub);
CommandRun eval_command(CLI::App& sub);
CommandRun select_command(CLI::App& sub);
CommandRun plot_command(CLI::App& sub);
CommandRun bench_rl_command(CLI::App& sub);
// Seeing it
CommandRun demo_command(CLI::App& sub);
CommandRun view_command(CLI::App& sub);
CommandRun drop_command(CLI::App& sub);
CommandRun step_response_command(CLI::App& sub);
// DDS participants and tools
CommandRun launch_command(CLI::App& sub);
CommandRun twin_command(CLI::App& sub);
CommandRun control_command(CLI::App& sub);
CommandRun policy_command(CLI::App& sub);
CommandRun publish_weights_command(CLI::App& sub);
CommandRun px4_bridge_command(CLI::App& sub);
CommandRun px4_sim_command(CLI::App& sub);
CommandRun security_command(CLI::App& sub);
CommandRun discovery_server_command(CLI::App& sub);

/// `--angles`' comma-separated incline list, each in [0, π/2) rad (eval_command.cpp); throws
/// std::runtime_error naming a bad entry.
[[nodiscard]] std::vector<double> parse_angles(const std::string& text);

/// For a subcommand whose participants talk DDS (participant_options.cpp): `--discovery-server
/// LIST` and, with `security`, `--security DIR`.
void add_dds_options(CLI::App& sub, bool security = true);
/// `--rt-priority N`: the participant's process under SCHED_FIFO (participant_options.cpp).
void add_realtime_priority_option(CLI::App& sub);

}  // namespace perch::twin
