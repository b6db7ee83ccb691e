// `perch control`: the geometric controller as a DDS participant (control_participant.h).
#include <CLI/CLI.hpp>

#include "training/landing_benchmark.h"
#include "training/landing_rules.h"
#include "twin/app/command.h"
#include "twin/dds/dds_waiter.h"
#include "twin/participants/control_participant.h"

namespace perch::twin {
namespace {}  // namespace

CommandRun control_command(CLI::App& sub) {
  auto o = std::make_shared<ControlParticipantOptions>();
  auto source = std::make_shared<std::string>("goal");
  auto offset = std::make_shared<std::vector<double>>(std::vector<double>{0.0, 0.0, 0.0});
  auto clock = std::make_shared<std::string>("lockstep");
  auto task_config = std::make_shared<std::string>();
  auto task_weights = std::make_shared<std::string>();
  sub.add_option("--ns", o->ns, "Namespace of the twin set")->capture_default_str();
  sub.add_option("--domain", o->domain_id, "DDS domain id, 0..232")->capture_default_str();
  add_dds_options(sub);
  add_realtime_priority_option(sub);
  sub.add_option("--airframe", o->airframe, "Airframe and gains (control/gains/<name>.toml)")->capture_default_str();
  sub.add_option("--setpoint", *source, "goal (fly to the landing goal) or policy (PositionSetpoint_ topic)")
      ->check(CLI::IsMember({"goal", "policy"}))
      ->capture_default_str();
  sub.add_option("--policy-period", o->policy_period_steps, "Physics steps per policy tick")->capture_default_str();
  sub.add_option("--dt", o->dt_s, "The twin's physics step, s")->capture_default_str();
  sub.add_option("--goal-offset", *offset, "goal setpoints: offset x,y,z added to the goal, m")
      ->delimiter(',')
      ->expected(3)
      ->capture_default_str();
  sub.add_option("--clock", *clock,
                 "lockstep (answer every state in order) or realtime (answer only the newest state, hold the newest "
                 "setpoint)")
      ->check(CLI::IsMember({"lockstep", "realtime"}))
      ->capture_default_str();
  sub.add_option("--brake-after", o->brake_after_s,
                 "Real time, --setpoint policy: no new setpoint for this long -> fly to rest where the drone is "
                 "until one comes again, s (>= --setpoint-timeout: no brake)")
      ->capture_default_str();
  sub.add_option("--setpoint-timeout", o->setpoint_timeout_s,
                 "Real time, --setpoint policy: no new setpoint for this long (the policy died or stalled), or the "
                 "twin in its safe state -> hold the position where the brake began, at rest, for the rest of the "
                 "episode, s")
      ->capture_default_str();
  sub.add_option("--wait-timeout", o->wait_timeout_s, "Lockstep: give up waiting for a goal or setpoint, s")
      ->capture_default_str();
  auto max_tilt = std::make_shared<double>(0.0);
  CLI::Option* max_tilt_option =
      sub.add_option("--max-tilt", *max_tilt, "Override the gains' tilt limit, rad, (0, pi/2)");
  sub.add_option("--task-config", *task_config,
                 "Fly the landing task of this training config TOML: airframe, dt, policy period and max tilt "
                 "from it (overrides those options)")
      ->check(CLI::ExistingFile);
  sub.add_option("--task-of-weights", *task_weights,
                 "Like --task-config, with the config that trained these weights (NAME.config.toml beside NAME.pnw)")
      ->check(CLI::ExistingFile);
  return [o, source, offset, clock, task_config, task_weights, max_tilt, max_tilt_option] {
    if (max_tilt_option->count() > 0) o->max_tilt_rad = *max_tilt;
    if (!task_config->empty() || !task_weights->empty()) {
      const training::TaskConfig task = task_config->empty() ? training::task_config_for_weights(*task_weights)
                                                             : training::load_training_config(*task_config).task;
      if (task.controller != "geometric") {
        // A DDS twin set would fly the wrong controller: refuse rather than differ from in-process.
        throw std::invalid_argument(
            "perch control: the task flies task.controller = \"" + task.controller +
            "\" (PX4's cascade); perch control is perch's geometric controller. Train and evaluate that task "
            "in-process (perch train / eval), fly it through perch px4-sim + px4-bridge (docs/px4.md)");
      }
      // The task's airframe, physics step, policy period and tilt limit (training/landing_rules.h).
      o->airframe = task.airframe;
      o->dt_s = task.physics_dt_s;
      o->policy_period_steps = training::physics_steps_per_action(task);
      o->max_tilt_rad = task.max_tilt_rad;
    }
    o->source = *source == "policy" ? SetpointSource::kPolicy : SetpointSource::kGoal;
    o->goal_offset_W = Eigen::Vector3d((*offset)[0], (*offset)[1], (*offset)[2]);
    o->lockstep = *clock == "lockstep";
    o->validate();
    ShutdownSignal shutdown;
    return run_control_participant(*o, shutdown);
  };
}

}  // namespace perch::twin
