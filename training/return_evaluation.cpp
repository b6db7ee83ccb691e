#include "training/return_evaluation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <thread>
#include <vector>

namespace perch::training {

ReturnStats evaluate_returns(const std::function<std::unique_ptr<GoalEnv>()>& make_env, const ActorSnapshot* actor,
                             int episodes, std::uint64_t seed, int threads) {
  if (episodes < 1)
    throw std::invalid_argument("evaluate_returns: episodes must be >= 1, got " + std::to_string(episodes));
  threads = std::clamp(threads, 1, 2);
  std::vector<RolloutResult> results(static_cast<std::size_t>(episodes));
  bool own_reward = false;
  const auto work = [&](int part) {
    const std::unique_ptr<GoalEnv> env = make_env();
    if (part == 0) own_reward = env->has_step_reward();
    for (int i = part; i < episodes; i += threads) {
      std::mt19937_64 rng(seed + static_cast<std::uint64_t>(i));
      const EpisodeStart start = env->sample_start(rng, -1.0);
      std::unique_ptr<ActorRunner> runner;
      if (actor != nullptr) runner = std::make_unique<ActorRunner>(*actor, ExplorationNoise{}, rng);
      const ActionSource source = [&](GoalEnv& e, const Eigen::VectorXd& goal, const Eigen::VectorXd& obs) {
        return runner ? runner->act(goal, obs, rng) : e.demonstrator_action();
      };
      results[static_cast<std::size_t>(i)] = run_episode(*env, start, source);
    }
  };
  if (threads == 1) {
    work(0);
  } else {
    std::thread second(work, 1);
    work(0);
    second.join();
  }
  ReturnStats stats;
  stats.episodes = episodes;
  stats.own_reward = own_reward;
  for (std::size_t i = 0; i < results.size(); ++i) {
    const RolloutResult& r = results[i];
    EpisodeReturn e;
    e.seed = seed + i;
    e.episode_return = r.episode_return;
    e.length = static_cast<int>(r.episode.length());
    e.truncated = r.episode.end == EpisodeEnd::kTruncated;
    e.last_reward = r.episode.reward.size() > 0 ? r.episode.reward(r.episode.reward.size() - 1) : 0.0;
    e.goal_reached = r.goal_reached;
    stats.per_episode.push_back(e);
    stats.mean += r.episode_return / episodes;
    stats.mean_length += static_cast<double>(r.episode.length()) / episodes;
    stats.goal_rate += (r.goal_reached ? 1.0 : 0.0) / episodes;
  }
  double var = 0.0;
  for (const RolloutResult& r : results) var += (r.episode_return - stats.mean) * (r.episode_return - stats.mean);
  stats.std = std::sqrt(var / episodes);
  return stats;
}

std::string episodes_csv(const ReturnStats& stats) {
  std::string out = "seed,return,length,end,last_reward,goal\n";
  char row[160];
  for (const EpisodeReturn& e : stats.per_episode) {
    std::snprintf(row, sizeof row, "%llu,%.6f,%d,%s,%.6f,%d\n", static_cast<unsigned long long>(e.seed),
                  e.episode_return, e.length, e.truncated ? "truncated" : "terminal", e.last_reward,
                  e.goal_reached ? 1 : 0);
    out += row;
  }
  return out;
}

}  // namespace perch::training
