#pragma once
// Hindsight Experience Replay (thesis §4.1, Alg. 5; Andrychowicz et al. 2017).
//
// Relabelling happens when a minibatch is drawn, not when the episode is stored: a sampled
// transition keeps its goal with probability 1/(1+k) and gets a hindsight goal with probability
// k/(1+k). In expectation this is Alg. 5's "store the transition plus k relabelled copies", without
// k+1 copies in memory, and the relabelled reward is recomputed from the achieved goal.
//
// Strategies (thesis §6.2.1):
//   future  — the achieved goal of a uniformly drawn later state s_{t'}, t < t' ≤ L
//   episode — the achieved goal of a uniformly drawn state of the same episode, 0 < t' ≤ L
//   final   — the achieved goal of the episode's last state s_L

#include <random>
#include <string>

#include <Eigen/Core>

#include "training/episode.h"
#include "training/replay_buffer.h"

namespace perch::training {

enum class HerStrategy { kNone, kFuture, kEpisode, kFinal };

/// "none" | "future" | "episode" | "final"; throws std::invalid_argument naming the value.
[[nodiscard]] HerStrategy parse_her_strategy(const std::string& name);
[[nodiscard]] const char* to_string(HerStrategy strategy);

struct HerParams {
  HerStrategy strategy = HerStrategy::kFuture;  ///< thesis chose `future` for the quadcopter
  int k = 4;                                    ///< relabelled goals per real one (thesis §6.2.1: k = 4)

  /// Probability that a sampled transition is relabelled: k/(1+k), 0 without HER.
  [[nodiscard]] double relabel_probability() const;
};

/// n-step returns (Sutton & Barto §7.1; DDPGfD, Večerík et al. 2017, uses them on demonstration
/// data): the target of s_t sums the next n rewards and bootstraps from s_{t+n},
/// y = Σ_{i<k} γ^i r_{t+i} + γ^k Q'(s_{t+k}), k ≤ n, ending early at a terminal state, a reached
/// goal (goal_is_terminal) or the episode's last state. n = 1 is the one-step TD target of Alg. 4.
/// The intermediate actions are the behaviour policy's, so for n > 1 the target is biased toward
/// that policy's value (uncorrected, as in DDPGfD and Ape-X).
struct ReturnParams {
  int n_step = 1;       ///< n ≥ 1
  double gamma = 0.99;  ///< the learner's discount γ, (0, 1)
};

/// A transition ready for the learner: goal (possibly relabelled), recomputed return, bootstrap.
struct RelabelledTransition {
  TransitionRef ref;
  Eigen::VectorXd goal;
  double reward = 0.0;  ///< Σ_{i<k} γ^i r_{t+i} (the one-step reward for k = 1)
  /// Multiplier of γ·Q'(s_{t+k}) in the target: 0 when s_{t+k} is terminal, else γ^{k−1}
  /// (1 for k = 1, truncations included)
  double bootstrap = 1.0;
  int steps = 1;  ///< k: the target bootstraps from s_{t+k}
  bool relabelled = false;
};

/// The state index t' whose achieved goal relabels step t (Alg. 5's S(current episode)), or −1
/// when the episode has no state to offer (`last_counts` false: s_L may not be a goal, and the
/// strategy's range held only s_L).
[[nodiscard]] int hindsight_index(HerStrategy strategy, int t, int length, std::mt19937_64& rng,
                                  bool last_counts = true);

/// Return and bootstrap of transition `ref` under `goal` (eq. 6.1–6.2 on the states reached):
/// the return stops with bootstrap 0 when the goal is reached and the task treats that as
/// terminal, or at the last transition of an episode that ended in a terminal state; otherwise
/// it bootstraps after `returns.n_step` steps or at the episode's last state. A last state that
/// may not count (Episode::last_state_counts) has reward 0 under every goal.
[[nodiscard]] RelabelledTransition label_transition(const GoalTaskSpec& spec, TransitionRef ref,
                                                    const Eigen::VectorXd& goal, bool relabelled,
                                                    const ReturnParams& returns = {});

/// Draws the goal for a sampled transition per `params` and labels it.
[[nodiscard]] RelabelledTransition relabel(const GoalTaskSpec& spec, const HerParams& params, TransitionRef ref,
                                           std::mt19937_64& rng, const ReturnParams& returns = {});

}  // namespace perch::training
