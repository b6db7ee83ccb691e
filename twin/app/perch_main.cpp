// perch: one executable, one subcommand per participant or tool (`perch --help` lists them).
#include <cstdio>
#include <exception>
#include <map>

#include <CLI/CLI.hpp>

#include "twin/app/command.h"

namespace {

struct CommandEntry {
  const char* name;
  const char* description;
  perch::twin::CommandSetup setup;
};

// Every subcommand, in the order of `perch --help`.
const CommandEntry kCommands[] = {
    {"demo", "Land once on the inclined camera with the shipped policy; print the verdict, write pictures",
     &perch::twin::demo_command},
    {"train",
     "Train the landing policy (TD3 + HER + demonstrations) into a run directory; --source dds: from "
     "twin sets over DDS",
     &perch::twin::train_command},
    {"eval", "Landing benchmark of a trained policy or the demonstrator (design.md §8)", &perch::twin::eval_command},
    {"select", "Choose a run's policy among its checkpoints on validation episodes (never the benchmark's seeds)",
     &perch::twin::select_command},
    {"plot", "Plot training curves (success vs Q-function updates) as PNG", &perch::twin::plot_command},
    {"bench-rl", "RL reference suite: train a reference config on several seeds, table of returns",
     &perch::twin::bench_rl_command},
    {"view", "Render an episode off-screen (OSMesa): snapshots, filmstrip, animation, live",
     &perch::twin::view_command},
    {"drop", "Scripted feet-first touchdown on the inclined plate in the Bullet twin; prints the landing verdict",
     &perch::twin::drop_command},
    {"step-response", "Closed-loop step responses of the geometric controller (table of docs/control.md)",
     &perch::twin::step_response_command},
    {"launch", "Start twin sets (twin + control [+ policy]) as child processes", &perch::twin::launch_command},
    {"twin", "Physics twin as a DDS participant (lockstep or real time)", &perch::twin::twin_command},
    {"control", "Geometric controller as a DDS participant", &perch::twin::control_command},
    {"policy", "Trained policy as a DDS participant", &perch::twin::policy_command},
    {"publish-weights", "Publish a weights file on rt/perch/policy_weights for the policy participants",
     &perch::twin::publish_weights_command},
    {"px4-bridge", "Real-drone bridge: PX4 uXRCE-DDS topics <-> perch topics (NED/FRD <-> ENU/FLU)",
     &perch::twin::px4_bridge_command},
    {"px4-sim",
     "PX4-interface vehicle in the twin (PX4's topics, controller cascade and offboard rules): PX4 SITL's stand-in",
     &perch::twin::px4_sim_command},
    {"security", "DDS Security: create (init) and check the keys, certificates and permissions of every role",
     &perch::twin::security_command},
    {"discovery-server", "A Fast DDS discovery server for participants on several hosts (docs/dds.md)",
     &perch::twin::discovery_server_command},
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"perch — learn to land a quadcopter on an inclined camera, and fly it over DDS"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "perch 0.1.0");
  std::map<const CLI::App*, perch::twin::CommandRun> runs;
  for (const CommandEntry& c : kCommands) {
    CLI::App* sub = app.add_subcommand(c.name, c.description);
    runs[sub] = c.setup(*sub);
  }
  try {
    app.parse(argc, argv);
    for (const auto& [sub, run] : runs) {
      if (sub->parsed()) return run();
    }
    return 1;  // require_subcommand(1) makes this unreachable
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "perch: error: %s\n", e.what());
    return 1;
  }
}
