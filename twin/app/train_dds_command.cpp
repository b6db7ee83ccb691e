// `perch train-dds`, also `perch train --source dds` (twin/app/perch_main.cpp routes it here): the
// trainer fed by episodes that twin sets stream over DDS, publishing the actor's weights
// (twin/trainer/dds_train.h). A separate command from `perch train` (training/, in-process rollouts) so
// that the training library stays DDS-free; same config files.
#include <sstream>

#include <CLI/CLI.hpp>

#include "training/training_config.h"
#include "twin/app/command_registry.h"
#include "twin/trainer/dds_train.h"
#include "twin/dds/dds_waiter.h"

namespace perch::twin {
namespace {

void setup(CLI::App& sub) {
  auto o = std::make_shared<DdsTrainOptions>();
  auto config = std::make_shared<std::string>(std::string(PERCH_SOURCE_DIR) + "/training/configs/default.toml");
  auto ns_allow = std::make_shared<std::string>();
  auto updates = std::make_shared<std::int64_t>(-1);
  auto seed = std::make_shared<std::int64_t>(-1);
  auto out = std::make_shared<std::string>();
  sub.add_option("--config", *config, "Training config TOML (training/configs/*.toml): task, TD3, HER, schedule")
      ->check(CLI::ExistingFile)
      ->capture_default_str();
  sub.add_option("--domain", o->domain_id, "DDS domain id, 0..232")->capture_default_str();
  sub.add_option("--ns-allow", *ns_allow, "Comma-separated twin-set namespaces to accept (default: every set)");
  sub.add_option("--updates", *updates, "Q-function updates (overrides schedule.updates)")->check(CLI::NonNegativeNumber);
  sub.add_option("--seed", *seed, "Seed (overrides the config's)")->check(CLI::NonNegativeNumber);
  sub.add_option("--publish-every", o->publish_every_updates, "Publish the actor on rt/perch/policy_weights every K updates")
      ->capture_default_str();
  sub.add_option("--episodes", o->max_episodes, "Stop after this many accepted episodes (0: no limit)")
      ->capture_default_str();
  sub.add_option("--idle-timeout", o->idle_timeout_s, "Stop when no episode arrived for this long, s (0: never)")
      ->capture_default_str();
  sub.add_option("--out", *out, "Directory for actor.pnw (rewritten at each publication) and config.toml");
  sub.add_flag("--quiet", o->quiet, "No line per weights publication");
  sub.callback([o, config, ns_allow, updates, seed, out] {
    o->config = training::load_training_config(*config);
    if (*updates >= 0) o->config.schedule.updates = *updates;
    if (*seed >= 0) o->config.seed = static_cast<std::uint64_t>(*seed);
    std::stringstream ss(*ns_allow);
    for (std::string ns; std::getline(ss, ns, ',');) {
      if (!ns.empty()) o->ns_allow.insert(ns);
    }
    o->out = *out;
    o->validate();
    ShutdownSignal shutdown;
    cli::command_exit_code() = run_dds_trainer(*o, shutdown);
  });
}

const cli::CommandRegistrar reg{"train-dds",
                                "Trainer fed by twin sets over DDS; publishes policy weights (= perch train --source dds)",
                                &setup};

}  // namespace
}  // namespace perch::twin
