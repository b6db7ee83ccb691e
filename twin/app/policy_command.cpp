// `perch policy`: the trained actor as a DDS participant (twin/participants/policy_participant.h).
#include <CLI/CLI.hpp>

#include "twin/app/command.h"
#include "twin/dds/dds_waiter.h"
#include "twin/participants/policy_participant.h"

namespace perch::twin {

CommandRun policy_command(CLI::App& sub) {
  auto o = std::make_shared<PolicyParticipantOptions>();
  auto clock = std::make_shared<std::string>("lockstep");
  sub.add_option("--ns", o->ns, "Namespace of the twin set")->capture_default_str();
  sub.add_option("--domain", o->domain_id, "DDS domain id, 0..232")->capture_default_str();
  add_dds_options(sub);
  add_realtime_priority_option(sub);
  sub.add_option("--weights", o->weights, "Actor weights file (docs/networks.md) to fly")->required();
  sub.add_option(
         "--task-config", o->task_config,
         "Training config TOML of the task (default: NAME.config.toml beside NAME.pnw, or the run's config.toml)")
      ->check(CLI::ExistingFile);
  sub.add_option("--weights-version", o->weights_version,
                 "Version of the file's weights: DDS weights are accepted only with a higher version")
      ->capture_default_str();
  sub.add_option("--clock", *clock, "lockstep (answer every tick in order) or realtime (newest state)")
      ->check(CLI::IsMember({"lockstep", "realtime"}))
      ->capture_default_str();
  sub.add_option("--wait-timeout", o->wait_timeout_s, "Lockstep: give up waiting for an episode's goal, s")
      ->capture_default_str();
  sub.add_option("--action-noise", o->exploration.action_noise,
                 "Training sets: σ of the Gaussian noise on each action (as the config's exploration.action_noise)")
      ->capture_default_str();
  sub.add_option("--parameter-noise", o->exploration.parameter_noise_sigma,
                 "Training sets: σ of a perturbed actor drawn each episode (fixed; 0: none)")
      ->capture_default_str();
  sub.add_flag(
      "--exploration-from-trainer", o->exploration_from_trainer,
      "Training sets: fly each new episode with the exploration the trainer asks for (rt/perch/trainer_demand: "
      "annealed action noise, adapted parameter noise, warm-up, noise-free share); --action-noise and "
      "--parameter-noise until it has spoken");
  sub.add_option("--explore-seed", o->exploration_seed, "Seed of the exploration draws")->capture_default_str();
  sub.footer("Exit codes: 0 done, 2 lockstep wait timed out, 128+N on signal N.");
  return [o, clock] {
    o->lockstep = *clock == "lockstep";
    o->validate();
    ShutdownSignal shutdown;
    return run_policy_participant(*o, shutdown);
  };
}

}  // namespace perch::twin
