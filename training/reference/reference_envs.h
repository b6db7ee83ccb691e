#pragma once
// The task a training config names (TrainingConfig::env): the landing task or one of the
// reference suite's standard environments (docs/rl-reference.md), for `perch train` and
// `perch eval`.

#include <functional>
#include <memory>

#include "training/goal_env.h"
#include "training/training_config.h"

namespace perch::training::reference {

using EnvFactory = std::function<std::unique_ptr<GoalEnv>()>;

/// A factory of the config's env: "landing" (LandingTask in learning mode, from config.task),
/// "pendulum" (Pendulum-v1), "lunar" (LunarLanderContinuous) or "lunar-goal" (the thesis'
/// goal-conditioned lander, §6.1.2). Throws std::invalid_argument naming an unknown env.
[[nodiscard]] EnvFactory env_factory(const TrainingConfig& config);

/// Whether the config's env is one of the reference suite's (judged by its return, not by the
/// landing benchmark).
[[nodiscard]] bool is_reference_env(const TrainingConfig& config);

}  // namespace perch::training::reference
