#include "training/hindsight_relabel.h"

#include <stdexcept>

namespace perch::training {

HerStrategy parse_her_strategy(const std::string& name) {
  if (name == "none") return HerStrategy::kNone;
  if (name == "future") return HerStrategy::kFuture;
  if (name == "episode") return HerStrategy::kEpisode;
  if (name == "final") return HerStrategy::kFinal;
  throw std::invalid_argument("her.strategy must be one of none|future|episode|final, got \"" +
                              name + "\"");
}

const char* to_string(HerStrategy strategy) {
  switch (strategy) {
    case HerStrategy::kNone: return "none";
    case HerStrategy::kFuture: return "future";
    case HerStrategy::kEpisode: return "episode";
    case HerStrategy::kFinal: return "final";
  }
  return "none";
}

double HerParams::relabel_probability() const {
  if (strategy == HerStrategy::kNone || k <= 0) return 0.0;
  return static_cast<double>(k) / (1.0 + k);
}

int hindsight_index(HerStrategy strategy, int t, int length, std::mt19937_64& rng) {
  switch (strategy) {
    case HerStrategy::kFuture: {
      // A state after the transition's own next state or that state itself: t+1 ≤ t' ≤ L.
      std::uniform_int_distribution<int> pick(t + 1, length);
      return pick(rng);
    }
    case HerStrategy::kEpisode: {
      std::uniform_int_distribution<int> pick(1, length);
      return pick(rng);
    }
    case HerStrategy::kFinal:
    case HerStrategy::kNone:
      return length;
  }
  return length;
}

RelabelledTransition label_transition(const GoalTaskSpec& spec, TransitionRef ref,
                                      const Eigen::VectorXd& goal, bool relabelled) {
  const Episode& ep = *ref.episode;
  RelabelledTransition out;
  out.ref = ref;
  out.goal = goal;
  out.relabelled = relabelled;
  // The reward of (s_t, a_t, s_{t+1}) is judged on the state the action led to.
  out.reward = spec.reward(ep.achieved_goal.col(ref.t + 1), goal);
  const bool last = ref.t + 1 == ep.length();
  const bool reached_terminal = spec.goal_is_terminal && out.reward > 0.5;
  const bool failed_terminal = last && ep.end == EpisodeEnd::kTerminal;
  out.bootstrap = (reached_terminal || failed_terminal) ? 0.0 : 1.0;
  return out;
}

RelabelledTransition relabel(const GoalTaskSpec& spec, const HerParams& params, TransitionRef ref,
                             std::mt19937_64& rng) {
  const Episode& ep = *ref.episode;
  std::bernoulli_distribution coin(params.relabel_probability());
  if (params.relabel_probability() > 0.0 && coin(rng)) {
    const int t_goal = hindsight_index(params.strategy, ref.t, ep.length(), rng);
    return label_transition(spec, ref, ep.achieved_goal.col(t_goal), true);
  }
  return label_transition(spec, ref, ep.goal, false);
}

}  // namespace perch::training
