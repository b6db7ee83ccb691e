// `perch publish-weights FILE`: publishes one weights file on rt/perch/policy_weights (latched)
// and exits once the policy participants acknowledged it — for tests and tools that hand a
// policy new weights without a trainer (twin/participants/policy_participant.h).
#include <CLI/CLI.hpp>

#include "twin/app/command.h"
#include "twin/dds/dds_waiter.h"
#include "twin/participants/policy_participant.h"

namespace perch::twin {

CommandRun publish_weights_command(CLI::App& sub) {
  auto o = std::make_shared<WeightsPublishOptions>();
  sub.add_option("weights", o->weights, "Actor weights file to publish")->required()->check(CLI::ExistingFile);
  sub.add_option("--domain", o->domain_id, "DDS domain id, 0..232")->capture_default_str();
  add_dds_options(sub);
  sub.add_option("--version", o->version, "Version to publish it as, >= 1")->capture_default_str();
  sub.add_option("--expect-readers", o->expected_readers, "Policy participants to wait for")->capture_default_str();
  sub.add_option("--timeout", o->timeout_s, "Give up after this, s (exit 3)")->capture_default_str();
  sub.footer("Exit codes: 0 acknowledged, 3 not delivered in time, 128+N on signal N.");
  return [o] {
    o->validate();
    ShutdownSignal shutdown;
    return publish_weights_file(*o, shutdown);
  };
}

}  // namespace perch::twin
