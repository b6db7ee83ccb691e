#include "training/reference/reference_envs.h"

#include <stdexcept>

#include "training/landing_task.h"
#include "training/reference/lunar_goal.h"
#include "training/reference/lunar_lander.h"
#include "training/reference/pendulum.h"

namespace perch::training::reference {

EnvFactory env_factory(const TrainingConfig& config) {
  if (config.env == "landing") {
    const TaskConfig task = config.task;
    return [task] { return std::make_unique<LandingTask>(task, LandingTask::Mode::kLearning); };
  }
  if (config.env == "pendulum") return [] { return std::make_unique<Pendulum>(); };
  if (config.env == "lunar") return [] { return std::make_unique<LunarLander>(); };
  if (config.env == "lunar-goal") return [] { return std::make_unique<LunarGoal>(); };
  throw std::invalid_argument("env must be one of landing|pendulum|lunar|lunar-goal, got \"" + config.env + "\"");
}

bool is_reference_env(const TrainingConfig& config) { return config.env != "landing"; }

}  // namespace perch::training::reference
