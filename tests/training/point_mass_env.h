#pragma once
// A small goal-reaching problem with a known answer, for testing TD3 + HER end to end: a 2-D
// point mass whose action is its velocity (p ← p + v_max·dt·a, v_max = 2 m/s, dt = 0.1 s, a ∈ [−1,1]²), a goal position
// drawn in [−1, 1]², reached when |p − g| < 0.1 per axis. The optimal policy flies straight at
// the goal, so a working learner reaches ≥ 95 % within the 20-step limit.

#include <cmath>

#include "training/goal_env.h"

namespace perch::training::testing {

class PointMassEnv final : public GoalEnv {
 public:
  static constexpr double kDt = 0.1;         // s per step
  static constexpr double kMaxSpeed = 2.0;   // m/s at |a| = 1
  static constexpr double kTolerance = 0.1;  // m per axis
  static constexpr int kSteps = 20;

  PointMassEnv() {
    spec_.feature_dim = 4;  // p (2), a_{t−1} (2)
    spec_.goal_dim = 2;
    spec_.obs_dim = 4;  // p − g (2), a_{t−1} (2)
    spec_.action_dim = 2;
    spec_.reward = [](const Eigen::Ref<const Eigen::VectorXd>& a, const Eigen::Ref<const Eigen::VectorXd>& d) {
      return (a - d).cwiseAbs().maxCoeff() < kTolerance ? 1.0 : 0.0;
    };
    spec_.observe = [](const Eigen::Ref<const Eigen::VectorXd>& f, const Eigen::Ref<const Eigen::VectorXd>& g,
                       Eigen::Ref<Eigen::VectorXd> o) {
      o.head<2>() = f.head<2>() - g;
      o.tail<2>() = f.tail<2>();
    };
  }
  const GoalTaskSpec& spec() const override { return spec_; }
  int max_steps() const override { return kSteps; }
  EpisodeStart sample_start(std::mt19937_64& rng, double) override {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    EpisodeStart s;
    s.goal = Eigen::Vector2d(u(rng), u(rng));
    s.features = Eigen::VectorXd::Zero(4);
    s.features.head<2>() = Eigen::Vector2d(u(rng), u(rng));
    return s;
  }
  void reset(const EpisodeStart& start) override {
    p_ = start.features.head<2>();
    a_prev_ = start.features.tail<2>();
    goal_ = start.goal;
  }
  StepStatus step(const Eigen::VectorXd& action) override {
    p_ += kMaxSpeed * kDt * action;
    a_prev_ = action;
    return p_.cwiseAbs().maxCoeff() > 3.0 ? StepStatus::kTerminal : StepStatus::kRunning;
  }
  Eigen::VectorXd demonstrator_action() override {
    // A sluggish, stable demonstrator: half speed toward the goal.
    return (0.5 * (goal_ - p_) / (kMaxSpeed * kDt)).cwiseMax(-0.5).cwiseMin(0.5);
  }
  Eigen::VectorXd features() const override {
    Eigen::VectorXd f(4);
    f << p_, a_prev_;
    return f;
  }
  Eigen::VectorXd achieved_goal() const override { return p_; }

 private:
  GoalTaskSpec spec_;
  Eigen::Vector2d p_ = Eigen::Vector2d::Zero(), a_prev_ = Eigen::Vector2d::Zero(), goal_ = Eigen::Vector2d::Zero();
};

}  // namespace perch::training::testing
