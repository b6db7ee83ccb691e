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

/// A transition ready for the learner: goal (possibly relabelled), recomputed reward, bootstrap.
struct RelabelledTransition {
  TransitionRef ref;
  Eigen::VectorXd goal;
  double reward = 0.0;
  double bootstrap = 1.0;  ///< 0: the next state is terminal; 1: bootstrap (incl. truncation)
  bool relabelled = false;
};

/// The state index t' whose achieved goal relabels step t (Alg. 5's S(current episode)).
[[nodiscard]] int hindsight_index(HerStrategy strategy, int t, int length, std::mt19937_64& rng);

/// Reward and bootstrap of transition `ref` under `goal` (eq. 6.1–6.2 on the next state):
/// bootstrap is 0 when the goal is reached and the task treats that as terminal, or when this is
/// the last transition of an episode that ended in a terminal state; otherwise 1.
[[nodiscard]] RelabelledTransition label_transition(const GoalTaskSpec& spec, TransitionRef ref,
                                                    const Eigen::VectorXd& goal, bool relabelled);

/// Draws the goal for a sampled transition per `params` and labels it.
[[nodiscard]] RelabelledTransition relabel(const GoalTaskSpec& spec, const HerParams& params,
                                           TransitionRef ref, std::mt19937_64& rng);

}  // namespace perch::training
