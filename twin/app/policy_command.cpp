// `perch policy`: the trained actor as a DDS participant (policy_participant.h), and a small
// weights publisher for tests and tools (`--publish-weights FILE --version V`).
#include <CLI/CLI.hpp>

#include "twin/app/command_registry.h"
#include "twin/dds/dds_waiter.h"
#include "twin/participants/policy_participant.h"

namespace perch::twin {
namespace {

void setup(CLI::App& sub) {
  auto o = std::make_shared<PolicyParticipantOptions>();
  auto clock = std::make_shared<std::string>("lockstep");
  auto pub = std::make_shared<WeightsPublishOptions>();
  auto publish_file = std::make_shared<std::string>();
  sub.add_option("--ns", o->ns, "Namespace of the twin set")->capture_default_str();
  sub.add_option("--domain", o->domain_id, "DDS domain id, 0..232")->capture_default_str();
  sub.add_option("--weights", o->weights, "Actor weights file (docs/networks.md) to fly");
  sub.add_option("--config", o->task_config,
                 "Training config TOML of the task (default: NAME.config.toml beside NAME.pnw, or the run's config.toml)");
  sub.add_option("--weights-version", o->weights_version,
                 "Version of the file's weights: DDS weights are accepted only with a higher version")
      ->capture_default_str();
  sub.add_option("--clock", *clock, "lockstep (answer every tick in order) or realtime (newest state)")
      ->check(CLI::IsMember({"lockstep", "realtime"}))
      ->capture_default_str();
  sub.add_option("--wait-timeout", o->wait_timeout_s, "Lockstep: give up waiting for an episode's goal, s")
      ->capture_default_str();
  sub.add_option("--publish-weights", *publish_file,
                 "Instead of flying: publish this weights file on rt/perch/policy_weights and exit once the "
                 "policy participants acknowledged it");
  sub.add_option("--version", pub->version, "--publish-weights: version to publish, >= 1")->capture_default_str();
  sub.add_option("--expect-readers", pub->expected_readers,
                 "--publish-weights: policy participants to wait for")
      ->capture_default_str();
  sub.add_option("--timeout", pub->timeout_s, "--publish-weights: give up after this, s (exit 3)")
      ->capture_default_str();
  sub.footer("Exit codes: 0 done, 2 lockstep wait timed out, 3 weights not delivered, 128+N on signal N.");
  sub.callback([o, clock, pub, publish_file] {
    if (!publish_file->empty()) {
      pub->domain_id = o->domain_id;
      pub->weights = *publish_file;
      pub->validate();
      ShutdownSignal shutdown;
      cli::command_exit_code() = publish_weights_file(*pub, shutdown);
      return;
    }
    o->lockstep = *clock == "lockstep";
    o->validate();
    ShutdownSignal shutdown;
    cli::command_exit_code() = run_policy_participant(*o, shutdown);
  });
}

const cli::CommandRegistrar reg{"policy", "Trained policy as a DDS participant (and a weights publisher)", &setup};

}  // namespace
}  // namespace perch::twin
