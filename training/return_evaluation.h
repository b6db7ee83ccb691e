#pragma once
// The reference suite's evaluation (docs/rl-reference.md): the undiscounted return of the
// deterministic actor on a task with its own reward (GoalEnv::has_step_reward), over episodes
// drawn from fixed seeds, as rl-baselines3-zoo and CleanRL report it.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "training/goal_env.h"
#include "training/rollout.h"

namespace perch::training {

/// One evaluation episode, as `perch eval --episodes-csv` writes it: how a seed's episodes fail
/// (LunarLander: a crash ends terminal with a last reward near −100, a rest with +100, a hover
/// runs into the time limit) is what the mean and std cannot say.
struct EpisodeReturn {
  std::uint64_t seed = 0;
  double episode_return = 0.0;
  int length = 0;            ///< policy steps
  bool truncated = false;    ///< ended by the time limit, not a terminal state
  double last_reward = 0.0;  ///< the task's own reward of the last step (0 for a sparse task)
  bool goal_reached = false;
};

struct ReturnStats {
  int episodes = 0;
  double mean = 0.0;         ///< mean return over the episodes
  double std = 0.0;          ///< population standard deviation of the returns
  double mean_length = 0.0;  ///< mean policy steps per episode
  double goal_rate = 0.0;    ///< episodes whose sparse goal was reached (goal-conditioned tasks)
  /// The task has its own reward (GoalEnv::has_step_reward): judged by the return; otherwise by
  /// the goal rate (a sparse goal task: the return is 0).
  bool own_reward = false;
  std::vector<EpisodeReturn> per_episode;  ///< in seed order
};

/// CSV with a header row: seed, return, length, end (terminal | truncated), last_reward, goal.
[[nodiscard]] std::string episodes_csv(const ReturnStats& stats);

/// Episode i starts from sample_start with an rng seeded `seed + i` and is flown by the actor
/// without noise, or by the task's demonstrator when `actor` is null. `threads` (1 or 2) splits
/// the episodes over that many envs from `make_env`; the result does not depend on it.
[[nodiscard]] ReturnStats evaluate_returns(const std::function<std::unique_ptr<GoalEnv>()>& make_env,
                                           const ActorSnapshot* actor, int episodes, std::uint64_t seed,
                                           int threads = 1);

}  // namespace perch::training
