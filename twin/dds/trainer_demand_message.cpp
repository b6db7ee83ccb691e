#include "twin/dds/trainer_demand_message.h"

#include <cmath>

namespace perch::twin {

TrainerDemandMsg to_message(std::int64_t updates, std::int64_t policy_steps, bool more_data,
                            const training::ExplorationNoise& exploration, double noise_free_probability,
                            double tolerance_scale) {
  TrainerDemandMsg m;
  m.updates(static_cast<std::uint64_t>(std::max<std::int64_t>(updates, 0)));
  m.policy_steps(static_cast<std::uint64_t>(std::max<std::int64_t>(policy_steps, 0)));
  m.more_data(more_data);
  m.action_noise(exploration.action_noise);
  m.parameter_noise_sigma(exploration.parameter_noise_sigma);
  m.random_action_probability(exploration.random_action_probability);
  m.noise_free_probability(noise_free_probability);
  m.tolerance_scale(tolerance_scale);
  return m;
}

std::string check(const TrainerDemandMsg& msg) {
  const auto level = [](const char* name, double v) -> std::string {
    if (std::isfinite(v) && v >= 0.0) return "";
    return std::string(name) + " must be finite and >= 0, got " + std::to_string(v);
  };
  const auto probability = [](const char* name, double v) -> std::string {
    if (v >= 0.0 && v <= 1.0) return "";  // false for NaN
    return std::string(name) + " must be in [0, 1], got " + std::to_string(v);
  };
  for (const std::string& why :
       {level("action_noise", msg.action_noise()), level("parameter_noise_sigma", msg.parameter_noise_sigma()),
        probability("random_action_probability", msg.random_action_probability()),
        probability("noise_free_probability", msg.noise_free_probability())}) {
    if (!why.empty()) return why;
  }
  if (!(std::isfinite(msg.tolerance_scale()) && msg.tolerance_scale() > 0.0)) {
    return "tolerance_scale must be finite and > 0, got " + std::to_string(msg.tolerance_scale());
  }
  return "";
}

training::ExplorationNoise episode_exploration(const TrainerDemandMsg& msg, std::mt19937_64& rng) {
  training::ExplorationNoise noise;
  const bool warmup = msg.random_action_probability() >= 1.0;
  if (!warmup && msg.noise_free_probability() > 0.0 && std::bernoulli_distribution(msg.noise_free_probability())(rng)) {
    return noise;
  }
  noise.action_noise = msg.action_noise();
  noise.parameter_noise_sigma = msg.parameter_noise_sigma();
  noise.random_action_probability = msg.random_action_probability();
  return noise;
}

}  // namespace perch::twin
