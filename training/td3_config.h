#pragma once
// Hyperparameters of the TD3 learner (thesis Alg. 4, Table A.1; Q-filter eq. 4.1–4.3).

#include <cstdint>

namespace perch::training {

struct Td3Config {
  double actor_lr = 1e-3;          ///< Adam step size of the actor (Table A.1), > 0
  double critic_lr = 1e-3;         ///< Adam step size of both critics (Table A.1), > 0
  double gamma = 0.99;             ///< discount factor (Table A.1), [0, 1]
  double tau = 5e-3;               ///< Polyak rate of the targets (Table A.1), (0, 1]
  int policy_delay = 2;            ///< actor and target step every d critic steps (Table A.1), ≥ 1
  double target_noise = 0.2;       ///< σ̃ of the target smoothing noise (Fujimoto et al. 2018), ≥ 0
  double target_noise_clip = 0.5;  ///< c, clip of that noise (Fujimoto et al. 2018), ≥ 0
  int batch_size = 256;            ///< N, transitions from R per update (Table A.1), ≥ 1
  int demo_batch_size = 128;       ///< N_D, transitions from R_D per update (Table A.1), ≥ 0
  double lambda_actor = 1.0;       ///< λ1 of eq. 4.2, weight of −mean Q(s, π(s)), ≥ 0
  double lambda_bc = 1.0 / 128.0;  ///< λ2 of eq. 4.2, weight of the summed BC loss (eq. 4.3);
                                   ///< 1/N_D makes it a mean over the demo batch (Nair et al. 2018
                                   ///< used λ2/λ1 ≈ 7.8), ≥ 0
  bool q_filter = true;            ///< apply the Q-filter of eq. 4.3 (false: plain eq. 4.1)
  /// The Q-filter compares min(Q1, Q2) instead of Q1 (the same pessimistic estimate the targets
  /// use), so one critic's over-estimate of the actor's own action cannot veto the label.
  bool q_filter_min = false;
  /// BC acts where Q(s, a_demo) > Q(s, π(s)) − margin (eq. 4.3 with a margin, ≥ 0): the actor
  /// sits at a local maximum of Q, so without one the label almost never passes.
  double q_filter_margin = 0.0;
  /// TD3+BC's normalisation (Fujimoto & Gu 2021): the policy-gradient weight is
  /// λ1 / mean |Q1(s, π(s))| over the batch (no gradient through the mean), so λ1 against the
  /// BC weight λ2 means the same whatever the scale the critic has reached.
  bool normalize_q = false;
  /// Clip the critic targets y to [target_min, target_max] (the range returns can take: [0, 1]
  /// for a sparse {0, 1} reward that ends the episode), so bootstrapped over-estimates cannot
  /// grow past what any return could be.
  bool clip_targets = false;
  double target_min = 0.0;
  double target_max = 1.0;
  double weight_decay = 0.0;   ///< Adam decoupled weight decay, both nets, ≥ 0
  double max_grad_norm = 0.0;  ///< clip of the global gradient norm, both nets; 0 = off

  // Read by the trainer that runs Td3 (training/trainer.h), not by Td3 itself:
  /// Anneal both step sizes linearly to 0 over schedule.updates (update k of N steps with
  /// (1 − k/N) × lr; CleanRL's `anneal_lr`): the late updates settle the actor instead of letting
  /// it wander from one minibatch's fit to the next's.
  bool anneal_lr = false;
  int n_step = 1;  ///< n-step returns on R samples, [1, 64] (hindsight_relabel.h)
  /// Keep a uniform average of the actor's weights over the last `average_actor_last` fraction
  /// of schedule.updates, every actor step (stochastic weight averaging: Izmailov et al. 2018;
  /// for deep RL, Nikishin et al. 2018), saved as actor_average.pnw beside actor.pnw. TD3's final
  /// actor swings from one minibatch's fit to the next; the average of its late iterates does
  /// not. Training is unchanged. [0, 1); 0 = off.
  double average_actor_last = 0.0;
};

/// Throws std::invalid_argument naming the bad field and value.
void validate(const Td3Config& config);

}  // namespace perch::training
