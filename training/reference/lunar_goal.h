#pragma once
// The thesis' goal-conditioned LunarLander (§6.1.2, Fig. 6.1): the reference lander
// (lunar_lander.h, unchanged dynamics) asked to reach a goal state above the ground, with the
// sparse binary reward of eq. 6.1 over the goal measures k = [x, y, ẋ, ẏ, θ, ω] (footnote 4):
// r = 1 when |k − k_g| < ε_k for every measure. Reaching the goal ends the episode (as in the
// landing task); a crash, leaving the screen or coming to rest ends it with nothing.
//
// Goals are drawn as the thesis' evaluation holds them: a position uniform in a box above the
// pad and its neighbours, zero velocity, θ_g = 0, ω_g = 0 (a hover). Goal and achieved goal are
// in the reference observation's scaled units (LunarLander::observation: x, y, ẋ, ẏ, θ, ω each
// of order 1), so HER's goals and the network's inputs share one scale; the tolerances are given
// in SI units and converted.
//
// The observation is the reference's 8 values and the goal error k − k_g (6), recomputed under
// a relabelled goal. The demonstrator is a hand PD lander in the spirit of the reference's
// heuristic, retargeted at the goal: tilt toward the goal's x, throttle toward its height. It is
// stable and non-optimized (it reaches the goal's tolerance box in some of its flights only:
// docs/rl-reference.md gives its rate).
//
// Deviations from the thesis: its goal box and tolerances are not published; these are ours
// (LunarGoalParams); the lander's time limit is 400 steps (8 s) instead of 1000.

#include "training/reference/lunar_lander.h"

namespace perch::training::reference {

struct LunarGoalParams {
  double goal_x_halfwidth_m = 4.0;          ///< goal x uniform in W/2 ± this (the pad is W/2 ± 2), m, (0, 9]
  double goal_y_min_m = 7.5;                ///< goal height range above the floor (the terrain is below 6.7 m), m
  double goal_y_max_m = 11.5;               ///< m, ≤ 13 (the lander starts at 13.3)
  double position_tolerance_m = 0.5;        ///< ε of x and y, m, > 0
  double velocity_tolerance_mps = 0.5;      ///< ε of ẋ and ẏ, m/s, > 0
  double angle_tolerance_rad = 0.2;         ///< ε of θ, rad, > 0
  double angular_rate_tolerance_rps = 0.5;  ///< ε of ω, rad/s, > 0
  int max_steps = 400;                      ///< time limit, policy steps at 50 Hz, ≥ 1
};

class LunarGoal final : public GoalEnv {
 public:
  static constexpr int kGoalDim = 6;
  static constexpr int kObsDim = LunarLander::kObsDim + kGoalDim;

  /// Throws std::invalid_argument naming a bad field.
  explicit LunarGoal(LunarGoalParams params = {});

  [[nodiscard]] const GoalTaskSpec& spec() const override { return spec_; }
  [[nodiscard]] int max_steps() const override { return params_.max_steps; }
  /// The reference's start (terrain, push) with a goal drawn from the box.
  [[nodiscard]] EpisodeStart sample_start(std::mt19937_64& rng, double angle_rad) override;
  void reset(const EpisodeStart& start) override;
  [[nodiscard]] StepStatus step(const Eigen::VectorXd& action) override;
  [[nodiscard]] Eigen::VectorXd demonstrator_action() override;
  [[nodiscard]] Eigen::VectorXd features() const override { return lander_.features(); }
  [[nodiscard]] Eigen::VectorXd achieved_goal() const override { return achieved(lander_.features()); }

  /// The goal measures of a feature vector, in the observation's scaled units.
  [[nodiscard]] static Eigen::VectorXd achieved(const Eigen::Ref<const Eigen::VectorXd>& features);
  /// The scaled goal of an SI goal [x, y, ẋ, ẏ, θ, ω] (m, m/s, rad, rad/s).
  [[nodiscard]] static Eigen::VectorXd scaled_goal(const Eigen::Ref<const Eigen::VectorXd>& si);
  [[nodiscard]] const LunarGoalParams& params() const { return params_; }

 private:
  LunarGoalParams params_;
  GoalTaskSpec spec_;
  LunarLander lander_;
  Eigen::VectorXd goal_;
};

}  // namespace perch::training::reference
