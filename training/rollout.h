#pragma once
// Running episodes: the actor as it flies (deterministic, Gaussian action noise, or a
// parameter-perturbed copy, Appendix B.2), the demonstrator, and the recorded Episode.

#include <functional>
#include <memory>
#include <random>

#include "policy/network.h"
#include "policy/policy_inference.h"
#include "training/goal_env.h"

namespace perch::training {

/// A copy of the actor's weights, taken from the learner (thread-safe to use apart from it).
struct ActorSnapshot {
  policy::NetworkSpec spec;
  policy::Vec<float> params;
};

/// Exploration applied to the actor's action while collecting training data.
struct ExplorationNoise {
  double action_noise = 0.0;               ///< σ of Gaussian noise added to a, then clipped
  double random_action_probability = 0.0;  ///< chance of a uniform random action instead
  double parameter_noise_sigma = 0.0;      ///< > 0: act with a perturbed copy of the actor
};

/// The actor as a per-episode controller (keeps the recurrent window for LSTM actors).
class ActorRunner {
 public:
  /// Builds the runner; parameter noise (if σ > 0) perturbs a copy of the weights with rng.
  ActorRunner(const ActorSnapshot& snapshot, const ExplorationNoise& noise, std::mt19937_64& rng);
  void reset();
  /// a = π(s | g) (+ exploration), clipped to [−1, 1].
  [[nodiscard]] Eigen::VectorXd act(const Eigen::VectorXd& goal, const Eigen::VectorXd& obs, std::mt19937_64& rng);

 private:
  std::unique_ptr<policy::PolicyInference> inference_;
  policy::InferenceState state_;
  ExplorationNoise noise_;
  Eigen::VectorXf goal_f_, obs_f_, action_f_;
};

/// Which controller flies an episode.
using ActionSource =
    std::function<Eigen::VectorXd(GoalEnv& env, const Eigen::VectorXd& goal, const Eigen::VectorXd& obs)>;

struct RolloutResult {
  Episode episode;
  bool goal_reached = false;     ///< the sparse reward was 1 at some step
  double episode_return = 0.0;   ///< Σ of the task's own rewards (GoalEnv::has_step_reward), else 0
  bool from_demo_state = false;  ///< started from a demonstration state (Trainer, §4.2.3), not a fresh draw
};

/// Runs one episode from `start` until the goal is reached (the task's goal_is_terminal), a
/// terminal state, or the time limit (a truncation), recording everything HER needs. With
/// `expert`, its action in every visited state is recorded too (Episode::expert_action; asked
/// before `source` acts, and never executed).
[[nodiscard]] RolloutResult run_episode(GoalEnv& env, const EpisodeStart& start, const ActionSource& source,
                                        const ActionSource* expert = nullptr);

}  // namespace perch::training
