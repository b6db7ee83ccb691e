#pragma once
// Hyperparameters of the TD3 learner (thesis Alg. 4, Table A.1; Q-filter eq. 4.1–4.3).

#include <cstdint>

namespace perch::training {

struct Td3Config {
  double actor_lr = 1e-3;           ///< Adam step size of the actor (Table A.1), > 0
  double critic_lr = 1e-3;          ///< Adam step size of both critics (Table A.1), > 0
  double gamma = 0.99;              ///< discount factor (Table A.1), [0, 1]
  double tau = 5e-3;                ///< Polyak rate of the targets (Table A.1), (0, 1]
  int policy_delay = 2;             ///< actor and target step every d critic steps (Table A.1), ≥ 1
  double target_noise = 0.2;        ///< σ̃ of the target smoothing noise (Fujimoto et al. 2018), ≥ 0
  double target_noise_clip = 0.5;   ///< c, clip of that noise (Fujimoto et al. 2018), ≥ 0
  int batch_size = 256;             ///< N, transitions from R per update (Table A.1), ≥ 1
  int demo_batch_size = 128;        ///< N_D, transitions from R_D per update (Table A.1), ≥ 0
  double lambda_actor = 1.0;        ///< λ1 of eq. 4.2, weight of −mean Q(s, π(s)), ≥ 0
  double lambda_bc = 1.0 / 128.0;   ///< λ2 of eq. 4.2, weight of the summed BC loss (eq. 4.3);
                                    ///< 1/N_D makes it a mean over the demo batch (Nair et al. 2018
                                    ///< used λ2/λ1 ≈ 7.8), ≥ 0
  bool q_filter = true;             ///< apply the Q-filter of eq. 4.3 (false: plain eq. 4.1)
  double weight_decay = 0.0;        ///< Adam decoupled weight decay, both nets, ≥ 0
  double max_grad_norm = 0.0;       ///< clip of the global gradient norm, both nets; 0 = off
};

/// Throws std::invalid_argument naming the bad field and value.
void validate(const Td3Config& config);

}  // namespace perch::training
