#include "training/hindsight_relabel.h"

#include <algorithm>
#include <stdexcept>

namespace perch::training {

HerStrategy parse_her_strategy(const std::string& name) {
  if (name == "none") return HerStrategy::kNone;
  if (name == "future") return HerStrategy::kFuture;
  if (name == "episode") return HerStrategy::kEpisode;
  if (name == "final") return HerStrategy::kFinal;
  throw std::invalid_argument("her.strategy must be one of none|future|episode|final, got \"" + name + "\"");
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

int hindsight_index(HerStrategy strategy, int t, int length, std::mt19937_64& rng, bool last_counts) {
  // The last state a goal may come from.
  const int last = last_counts ? length : length - 1;
  switch (strategy) {
    case HerStrategy::kFuture: {
      // A state after the transition's own next state or that state itself: t+1 ≤ t' ≤ L.
      if (last < t + 1) return -1;
      std::uniform_int_distribution<int> pick(t + 1, last);
      return pick(rng);
    }
    case HerStrategy::kEpisode: {
      if (last < 1) return -1;
      std::uniform_int_distribution<int> pick(1, last);
      return pick(rng);
    }
    case HerStrategy::kFinal:
    case HerStrategy::kNone: return last >= 1 ? last : -1;
  }
  return last;
}

RelabelledTransition label_transition(const GoalTaskSpec& spec, TransitionRef ref, const Eigen::VectorXd& goal,
                                      bool relabelled, const ReturnParams& returns) {
  const Episode& ep = *ref.episode;
  RelabelledTransition out;
  out.ref = ref;
  out.goal = goal;
  out.relabelled = relabelled;
  const int length = ep.length();
  const int n = std::max(1, returns.n_step);
  double sum = 0.0, discount = 1.0;  // discount = γ^k of the step being added
  int k = 0;
  bool terminal = false;
  for (;;) {
    // The reward of (s_{t+k}, a_{t+k}, s_{t+k+1}) is judged on the state the action led to.
    const int next = ref.t + k + 1;
    const bool counts = next < length || ep.last_state_counts;
    // The task's own reward where it has one (Episode::reward) and the goal is the episode's.
    const bool own = !relabelled && ep.reward.size() == length;
    const double r = own ? ep.reward[next - 1] : counts ? spec.reward(ep.achieved_goal.col(next), goal) : 0.0;
    sum += discount * r;
    ++k;
    const bool reached_terminal = spec.goal_is_terminal && r > 0.5;
    // A state the goal ends without its reward (GoalTaskSpec::ends) is judged only where the
    // reward did not already end the return.
    const bool failed_terminal =
        (next == length && ep.end == EpisodeEnd::kTerminal) ||
        (!reached_terminal && !own && counts && spec.ends && spec.ends(ep.achieved_goal.col(next), goal));
    if (reached_terminal || failed_terminal) {
      terminal = true;
      break;
    }
    if (next == length || k == n) break;
    discount *= returns.gamma;
  }
  out.reward = sum;
  out.steps = k;
  out.bootstrap = terminal ? 0.0 : discount;  // γ^{k−1}: the target adds γ · bootstrap · Q'
  return out;
}

RelabelledTransition relabel(const GoalTaskSpec& spec, const HerParams& params, TransitionRef ref, std::mt19937_64& rng,
                             const ReturnParams& returns) {
  const Episode& ep = *ref.episode;
  std::bernoulli_distribution coin(params.relabel_probability());
  if (params.relabel_probability() > 0.0 && coin(rng)) {
    const int t_goal = hindsight_index(params.strategy, ref.t, ep.length(), rng, ep.last_state_counts);
    if (t_goal >= 0) return label_transition(spec, ref, ep.achieved_goal.col(t_goal), true, returns);
  }
  return label_transition(spec, ref, ep.goal, false, returns);
}

}  // namespace perch::training
