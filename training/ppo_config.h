#pragma once
// Hyper-parameters of the PPO baseline (Schulman et al. 2017, "Proximal policy optimization
// algorithms"; GAE: Schulman et al. 2016; thesis §6.2.2, where PPO fails on the sparse landing
// task). Defaults are Stable-Baselines3's PPO defaults with rl-baselines3-zoo's
// LunarLanderContinuous-v2 entries (hyperparams/ppo.yml: 16 envs × 1024 steps, minibatch 64,
// 4 epochs, γ 0.999, λ 0.98, entropy 0.01).

#include <cstdint>

namespace perch::training {

struct PpoConfig {
  int envs = 16;                              ///< environments stepped side by side (SB3 n_envs), ≥ 1
  int steps_per_env = 1024;                   ///< steps per env in one rollout (SB3 n_steps), ≥ 1
  int minibatch = 64;                         ///< samples per gradient step (SB3 batch_size), ≥ 1
  int epochs = 4;                             ///< passes over a rollout (SB3 n_epochs), ≥ 1
  double gamma = 0.999;                       ///< discount, [0, 1]
  double gae_lambda = 0.98;                   ///< GAE λ, [0, 1]
  double clip = 0.2;                          ///< ε of the clipped surrogate, > 0
  double entropy_coef = 0.01;                 ///< weight of the entropy bonus, ≥ 0
  double value_coef = 0.5;                    ///< weight of the value loss, ≥ 0
  double learning_rate = 3e-4;                ///< Adam step size of every parameter, > 0
  double max_grad_norm = 0.5;                 ///< clip of the global gradient norm (all parameters); 0 = off
  double log_std_init = 0.0;                  ///< initial log σ of the Gaussian policy (state-independent)
  bool normalize_advantage = true;            ///< advantages standardized per minibatch (SB3's default)
  std::int64_t env_steps = 1000000;           ///< the budget, policy steps over all envs, ≥ 1
  std::int64_t eval_every_env_steps = 50000;  ///< progress evaluation period, ≥ 1
};

/// Throws std::invalid_argument naming the bad field and value.
void validate(const PpoConfig& config);

}  // namespace perch::training
