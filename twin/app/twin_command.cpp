// `perch twin`: the physics twin as a DDS participant (twin_participant.h).
#include <cstdio>

#include <CLI/CLI.hpp>

#include "training/landing_benchmark.h"
#include "twin/app/command.h"
#include "twin/dds/dds_waiter.h"
#include "twin/participants/twin_participant.h"

namespace perch::twin {
namespace {}  // namespace

CommandRun twin_command(CLI::App& sub) {
  auto o = std::make_shared<TwinParticipantOptions>();
  auto clock = std::make_shared<std::string>("lockstep");
  auto start = std::make_shared<std::vector<double>>(std::vector<double>{0.0, 0.0, 2.5});
  auto task_config = std::make_shared<std::string>();
  auto task_weights = std::make_shared<std::string>();
  sub.add_option("--ns", o->ns, "Namespace of this twin set: topics rt/<ns>/perch/...")->capture_default_str();
  sub.add_option("--domain", o->domain_id, "DDS domain id, 0..232")->capture_default_str();
  add_dds_options(sub);
  add_realtime_priority_option(sub);
  sub.add_option("--airframe", o->airframe, "Airframe name (physics/airframes/<name>.toml)")->capture_default_str();
  sub.add_option("--plate-angle", o->plate_angle_rad, "Incline of the camera's top plate, rad")->capture_default_str();
  sub.add_option("--dt", o->physics.dt_s, "Physics step, s")->capture_default_str();
  sub.add_option("--time-limit", o->physics.time_limit_s, "Episode time limit, s")->capture_default_str();
  sub.add_option("--clock", *clock, "lockstep (wait for each step's command) or realtime (wall clock)")
      ->check(CLI::IsMember({"lockstep", "realtime"}))
      ->capture_default_str();
  sub.add_option("--episodes", o->episodes, "Self-driven episodes to run (0: wait for TwinControl resets)")
      ->capture_default_str();
  sub.add_option("--seed", o->seed, "Seed of the first episode (seed+i for episode i+1)")->capture_default_str();
  sub.add_flag("--randomize", o->randomize_dynamics, "Randomize dynamics (thesis §3.1.1) from the seed");
  sub.add_option("--start", *start, "Start position x,y,z in W, m")->delimiter(',')->expected(3)->capture_default_str();
  sub.add_option("--expect-readers", o->expected_readers,
                 "drone_state readers to wait for before an episode (2 with a policy)")
      ->capture_default_str();
  sub.add_option("--expect-trainers", o->expected_trainers, "Episode-stream trainers to wait for before an episode")
      ->capture_default_str();
  sub.add_option("--discovery-timeout", o->discovery_timeout_s, "Give up waiting for the set after this, s")
      ->capture_default_str();
  sub.add_option("--lockstep-timeout", o->lockstep_timeout_s, "Abort when a step's command takes longer, s")
      ->capture_default_str();
  sub.add_option("--rate", o->realtime_rate, "Real time: simulated seconds per wall second")->capture_default_str();
  sub.add_option("--command-timeout", o->command_timeout_s, "Real time: watchdog limit on command age, s")
      ->capture_default_str();
  sub.add_option("--safe-descent", o->safe_descent_mps, "Real time: safe-state descent speed, m/s")
      ->capture_default_str();
  sub.add_option("--hold-after", o->hold_after_s,
                 "Real time: a command older than this is no longer replayed; the twin holds position until a "
                 "fresh one or the watchdog trips (>= --command-timeout: replay until the trip), s")
      ->capture_default_str();
  sub.add_flag("!--no-stream", o->stream_episodes, "Do not stream episode steps to trainers");
  sub.add_flag("--await-demand", o->await_demand,
               "Start each episode only while a trainer asks for data (rt/perch/trainer_demand; perch train --source "
               "dds): fly no faster than it learns");
  sub.add_option("--task-config", *task_config,
                 "Fly benchmark episodes of the landing task of this training config TOML (airframe, dt, time "
                 "limit from it, overriding those options): episode i starts as run_benchmark_episode with seed+i "
                 "at --plate-angle (< 0: drawn), motors cut at the goal (commit_at_goal)")
      ->check(CLI::ExistingFile);
  sub.add_option("--task-of-weights", *task_weights,
                 "Like --task-config, with the config that trained these weights (NAME.config.toml beside NAME.pnw)")
      ->check(CLI::ExistingFile);
  sub.add_flag(
      "--learning-episodes", o->learning_episodes,
      "With the task: fly its learning episodes for perch train --source dds (the same starts, no perch "
      "commit; each ends one step after the trainer's rows do: a terminal state, the learning goal at the "
      "scale of the trainer's demand, or the learning time limit); perch launch sets it for its trainer's policy sets");
  return [o, clock, start, task_config, task_weights] {
    if (!task_config->empty() || !task_weights->empty()) {
      o->with_task(task_config->empty() ? training::task_config_for_weights(*task_weights)
                                        : training::load_training_config(*task_config).task);
    }
    o->clock = *clock == "realtime" ? TwinClock::kRealtime : TwinClock::kLockstep;
    o->start_p_WB_W = Eigen::Vector3d((*start)[0], (*start)[1], (*start)[2]);
    o->validate();
    ShutdownSignal shutdown;
    return run_twin_participant(*o, shutdown);
  };
}

}  // namespace perch::twin
