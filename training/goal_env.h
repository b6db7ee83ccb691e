#pragma once
// The interface a goal-conditioned task offers the trainer and the benchmark: the landing task
// (landing_task.h) and the point-mass problem of the tests implement it. Parameters are fixed at
// construction; an episode is drawn (EpisodeStart) and the env is reset into it, which is also
// how training starts from a demonstration state (thesis §4.2.3).

#include <random>

#include <Eigen/Core>

#include "training/episode.h"

namespace perch::training {

/// Everything that defines an episode's start: world, dynamics, goal and first state.
struct EpisodeStart {
  Eigen::VectorXd context;     ///< task-defined world parameters (Episode::context)
  Eigen::VectorXd privileged;  ///< μ
  Eigen::VectorXd goal;        ///< desired goal
  Eigen::VectorXd features;    ///< first state's features (Episode::features column)
};

enum class StepStatus {
  kRunning,    ///< nothing ended the episode
  kTerminal,   ///< a terminal state: forbidden region, contact, out of bounds, or a failed step
  kTimeLimit,  ///< the task's own clock ran out before max_steps() (an episode reset to a state
               ///< mid-way, TaskConfig::clock_in_range): a truncation, bootstrapped
};

class GoalEnv {
 public:
  virtual ~GoalEnv() = default;
  [[nodiscard]] virtual const GoalTaskSpec& spec() const = 0;
  /// Policy steps before the time limit truncates an episode.
  [[nodiscard]] virtual int max_steps() const = 0;
  /// Draws a training/evaluation start. `angle_rad` < 0 draws the incline from the task's range;
  /// otherwise it fixes the incline (tasks without one ignore it).
  [[nodiscard]] virtual EpisodeStart sample_start(std::mt19937_64& rng, double angle_rad) = 0;
  /// Puts the env into `start` (any state of a recorded episode, with its context and μ).
  virtual void reset(const EpisodeStart& start) = 0;
  /// One policy step with a ∈ [−1, 1]^act_dim. Never throws.
  [[nodiscard]] virtual StepStatus step(const Eigen::VectorXd& action) = 0;
  /// The demonstrator's action in the current state (a stable, non-optimized policy in the same
  /// action space, design.md §4), for filling R_D.
  [[nodiscard]] virtual Eigen::VectorXd demonstrator_action() = 0;
  [[nodiscard]] virtual Eigen::VectorXd features() const = 0;
  /// The features of what the policy observes now: the true state through the task's
  /// observation channel (sensor noise and latency of μ, physics::ObservationModel). The truth
  /// when the task has no observation channel; features() stays the truth (rewards, resets, and
  /// what a clean-state critic could see).
  [[nodiscard]] virtual Eigen::VectorXd observed_features() const { return features(); }
  /// Whether observed_features() is features() in this episode (no noise, no latency).
  [[nodiscard]] virtual bool observation_is_truth() const { return true; }
  [[nodiscard]] virtual Eigen::VectorXd achieved_goal() const = 0;
  /// Whether the task has its own reward per step (the reference suite's dense rewards,
  /// training/reference/: Pendulum's cost, LunarLander's shaping): then step_reward() is the
  /// reward of the last step, stored in Episode::reward and used under the episode's own goal.
  /// false (the landing task): the reward is spec().reward of the achieved goal.
  [[nodiscard]] virtual bool has_step_reward() const { return false; }
  [[nodiscard]] virtual double step_reward() const { return 0.0; }
  /// Whether the current state may count as reaching a goal (the landing task: not once the
  /// last step touched anything, as the benchmark judges the goal before contact only).
  [[nodiscard]] virtual bool goal_counts() const { return true; }
  /// The trainer's progress through its budget, f in [0, 1], told before each training episode
  /// and each update, for a task's own curricula (the landing task's tolerance schedule). The
  /// reward of spec() may follow it: copies of the spec share it.
  virtual void set_progress(double /*f*/) {}
};

}  // namespace perch::training
