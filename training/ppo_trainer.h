#pragma once
// The on-policy loop of PPO (training/ppo.h) over any GoalEnv: config.ppo.envs copies of the
// task stepped side by side for steps_per_env steps, GAE, epochs of minibatch steps, repeat until
// config.ppo.env_steps. The reward is the task's own (GoalEnv::has_step_reward: the reference
// suite's dense rewards) or the sparse goal reward of spec() under the episode's goal (the landing
// task; a reached goal ends the episode where goal_is_terminal), the same rules as run_episode.
// A terminal state is not bootstrapped; a time limit is (γ V(s_{t+1}) added to its reward).
// Recurrent networks see each step as the window of its last network.history inputs, padded at
// an episode start with the first (PolicyInference's rule).
// Sequential and bit-for-bit reproducible from config.seed.

#include <atomic>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <random>
#include <vector>

#include "training/goal_env.h"
#include "training/ppo.h"
#include "training/rollout.h"
#include "training/training_config.h"

namespace perch::training {

/// Counters of a PPO run so far.
struct PpoStatus {
  std::int64_t env_steps = 0;       ///< policy steps over all envs
  std::int64_t episodes = 0;        ///< episodes finished
  std::int64_t rollouts = 0;        ///< rollouts collected (= updates)
  std::int64_t gradient_steps = 0;  ///< minibatch steps
  double recent_return = 0.0;       ///< mean return of the last 100 episodes
  double recent_goal_rate = 0.0;    ///< goal reached in the last 100 episodes
  PpoStats last;                    ///< the latest update's numbers
};

/// The actor (Gaussian mean) and value network specs of a task under a config: network.kind
/// (MLP or LSTM over network.history steps), network.hidden wide, linear heads, input [g; obs].
[[nodiscard]] policy::NetworkSpec ppo_actor_spec(const GoalTaskSpec& spec, const TrainingConfig& config);
[[nodiscard]] policy::NetworkSpec ppo_value_spec(const GoalTaskSpec& spec, const TrainingConfig& config);

class PpoTrainer {
 public:
  using EnvFactory = std::function<std::unique_ptr<GoalEnv>()>;

  /// Throws std::invalid_argument when the config asks for what this PPO does not do (an MLP
  /// with history > 1).
  PpoTrainer(const TrainingConfig& config, const EnvFactory& make_env);

  /// Rollouts and updates until config.ppo.env_steps, or until *stop turns true (checked between
  /// rollouts). Calls every(status) after the update whose rollout crossed a multiple of
  /// ppo.eval_every_env_steps, and at the end.
  void run(const std::atomic<bool>* stop, const std::function<void(const PpoStatus&)>& every);

  [[nodiscard]] ActorSnapshot snapshot() const;
  [[nodiscard]] Ppo& ppo() { return *ppo_; }
  [[nodiscard]] const PpoStatus& status() const { return status_; }
  /// The latest rollout (its advantages filled), for tests.
  [[nodiscard]] const PpoRollout& rollout() const { return rollout_; }

 private:
  struct Slot {
    std::unique_ptr<GoalEnv> env;
    EpisodeStart start;
    int t = 0;
    double episode_return = 0.0;
    bool goal_reached = false;
    Mat<float> window;  // (goal + obs) × T, the per-step inputs up to the current state
  };
  void begin_episode(Slot& slot);
  // Appends the current state's [g; obs] to the slot's window (first: fills it).
  void advance(Slot& slot, bool first);
  // The slot's window, stacked oldest first, into a column.
  void observe(const Slot& slot, Eigen::Ref<Eigen::VectorXf> column) const;
  // One env step of a slot with the flown action; fills the rollout's reward and done at column i.
  void step_slot(Slot& slot, const Eigen::VectorXd& action, Eigen::Index i);
  void collect();

  TrainingConfig config_;
  std::vector<Slot> slots_;
  std::unique_ptr<Ppo> ppo_;
  std::mt19937_64 rng_;
  PpoRollout rollout_;
  Mat<float> step_input_, step_action_, step_logp_, step_value_, one_input_, one_value_;
  std::deque<double> recent_return_, recent_goal_;
  PpoStatus status_;
};

}  // namespace perch::training
