#pragma once
// Pendulum-v1, the RL community's smallest continuous-control check, ported from Gymnasium
// (gymnasium/envs/classic_control/pendulum.py, Gymnasium v1.3.0-73-g3f0476a8c; the registration's
// max_episode_steps = 200) so perch's TD3 can be compared with published numbers (docs/rl-reference.md).
//
// θ = 0 is upright. One step of dt with torque u = max_torque · a, a ∈ [−1, 1]:
//   θ̇' = clip(θ̇ + (3g/(2l) sin θ + 3/(m l²) u) dt, ±max_speed),  θ' = θ + θ̇' dt   (semi-implicit Euler)
//   r  = −(normalize(θ)² + 0.1 θ̇² + 0.001 u²)                                    (the cost of the state left)
// Observation [cos θ, sin θ, θ̇]; start θ ~ U(−π, π), θ̇ ~ U(−1, 1). No goal (goal_dim 0), no
// terminal state: the 200-step limit is a truncation.
//
// Deviations from the reference: doubles throughout (Gymnasium returns float32 observations);
// the action is in [−1, 1] and scaled by max_torque here (SB3 rescales the same way).

#include "training/goal_env.h"

namespace perch::training::reference {

struct PendulumParams {
  double max_speed = 8.0;   ///< rad/s
  double max_torque = 2.0;  ///< N·m
  double dt = 0.05;         ///< s
  double g = 10.0;          ///< m/s²
  double m = 1.0;           ///< kg
  double l = 1.0;           ///< m
  int max_steps = 200;      ///< Pendulum-v1's TimeLimit
};

/// θ wrapped to [−π, π) (Gymnasium's angle_normalize).
[[nodiscard]] double angle_normalize(double theta);

class Pendulum final : public GoalEnv {
 public:
  explicit Pendulum(PendulumParams params = {});

  [[nodiscard]] const GoalTaskSpec& spec() const override { return spec_; }
  [[nodiscard]] int max_steps() const override { return params_.max_steps; }
  /// features = [θ, θ̇]; no context, μ or goal.
  [[nodiscard]] EpisodeStart sample_start(std::mt19937_64& rng, double angle_rad) override;
  void reset(const EpisodeStart& start) override;
  [[nodiscard]] StepStatus step(const Eigen::VectorXd& action) override;
  /// Energy pumping, then a PD catch near the top (Åström & Furuta 2000): a stable,
  /// non-optimized swing-up in the same action space.
  [[nodiscard]] Eigen::VectorXd demonstrator_action() override;
  [[nodiscard]] Eigen::VectorXd features() const override;
  [[nodiscard]] Eigen::VectorXd achieved_goal() const override { return Eigen::VectorXd(0); }
  [[nodiscard]] bool has_step_reward() const override { return true; }
  [[nodiscard]] double step_reward() const override { return reward_; }

  [[nodiscard]] const PendulumParams& params() const { return params_; }

 private:
  PendulumParams params_;
  GoalTaskSpec spec_;
  double theta_ = 0.0, theta_dot_ = 0.0, reward_ = 0.0;
};

}  // namespace perch::training::reference
