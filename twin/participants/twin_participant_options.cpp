#include "twin/participants/twin_participant.h"

#include <cmath>
#include <stdexcept>

#include "training/landing_rules.h"
#include "twin/dds/dds_names.h"

namespace perch::twin {

void TwinParticipantOptions::validate() const {
  const auto bad = [](const std::string& what) { throw std::invalid_argument("twin: " + what); };
  validate_namespace(ns);
  validate_domain_id(domain_id);
  if (!(std::abs(plate_angle_rad) < M_PI / 2))
    bad("plate angle must be in (-pi/2, pi/2) rad, got " + std::to_string(plate_angle_rad));
  if (episodes < 0) bad("episodes must be >= 0, got " + std::to_string(episodes));
  if (!start_p_WB_W.allFinite()) bad("start position must be finite");
  if (expected_readers < 1) bad("expected readers must be >= 1, got " + std::to_string(expected_readers));
  if (expected_trainers < 0) bad("expected trainers must be >= 0, got " + std::to_string(expected_trainers));
  if (expected_trainers > 0 && !stream_episodes) bad("expected trainers need the episode stream (drop --no-stream)");
  if (learning_episodes && !task) bad("--learning-episodes needs the task (--task-config or --task-of-weights)");
  if (await_demand && !stream_episodes) bad("--await-demand needs the episode stream (drop --no-stream)");
  if (!(discovery_timeout_s > 0)) bad("discovery timeout must be > 0 s, got " + std::to_string(discovery_timeout_s));
  if (!(lockstep_timeout_s > 0)) bad("lockstep timeout must be > 0 s, got " + std::to_string(lockstep_timeout_s));
  if (!(realtime_rate > 0 && realtime_rate <= 100))
    bad("realtime rate must be in (0, 100], got " + std::to_string(realtime_rate));
  if (!(command_timeout_s > 0)) bad("command timeout must be > 0 s, got " + std::to_string(command_timeout_s));
  if (!(safe_descent_mps > 0)) bad("safe descent speed must be > 0 m/s, got " + std::to_string(safe_descent_mps));
  if (!(hold_after_s > 0)) bad("hold-after must be > 0 s, got " + std::to_string(hold_after_s));
  // A command can arrive only once per wall period dt / rate: a hold-after within two periods
  // would hold at every step. (hold-after >= command timeout: no hold, nothing to check.)
  const double period_s = physics.dt_s / realtime_rate;
  if (clock == TwinClock::kRealtime && hold_after_s < command_timeout_s && hold_after_s <= 2 * period_s) {
    bad("hold-after must exceed two wall periods of the physics step (2 dt / rate = " + std::to_string(2 * period_s) +
        " s), got " + std::to_string(hold_after_s));
  }
}

void TwinParticipantOptions::with_task(const training::TaskConfig& task_config) {
  task = task_config;
  airframe = task_config.airframe;
  physics = training::task_twin_options(task_config);
}

}  // namespace perch::twin
