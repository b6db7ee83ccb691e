#include "training/reference/lunar_goal.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace perch::training::reference {
namespace {

constexpr double kWidth = 600.0 / 30.0;  // lunar_lander.py's W = VIEWPORT_W / SCALE, m

void check(bool ok, const std::string& field, double value) {
  if (!ok) throw std::invalid_argument("LunarGoal: " + field + " out of range, got " + std::to_string(value));
}

}  // namespace

Eigen::VectorXd LunarGoal::achieved(const Eigen::Ref<const Eigen::VectorXd>& features) {
  return LunarLander::observation(features).head<kGoalDim>();
}

Eigen::VectorXd LunarGoal::scaled_goal(const Eigen::Ref<const Eigen::VectorXd>& si) {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(LunarFeatures::kDim);
  const int l = LunarFeatures::kLander;
  f[l + 0] = si[0];  // x
  f[l + 1] = si[1];  // y
  f[l + 2] = si[4];  // θ
  f[l + 3] = si[2];  // ẋ
  f[l + 4] = si[3];  // ẏ
  f[l + 5] = si[5];  // ω
  return achieved(f);
}

LunarGoal::LunarGoal(LunarGoalParams params) : params_(params) {
  const LunarGoalParams& p = params;
  check(p.goal_x_halfwidth_m > 0 && p.goal_x_halfwidth_m <= 9, "goal_x_halfwidth_m", p.goal_x_halfwidth_m);
  check(p.goal_y_min_m > 0 && p.goal_y_min_m <= p.goal_y_max_m, "goal_y_min_m", p.goal_y_min_m);
  check(p.goal_y_max_m <= 13.0, "goal_y_max_m", p.goal_y_max_m);
  check(p.position_tolerance_m > 0, "position_tolerance_m", p.position_tolerance_m);
  check(p.velocity_tolerance_mps > 0, "velocity_tolerance_mps", p.velocity_tolerance_mps);
  check(p.angle_tolerance_rad > 0, "angle_tolerance_rad", p.angle_tolerance_rad);
  check(p.angular_rate_tolerance_rps > 0, "angular_rate_tolerance_rps", p.angular_rate_tolerance_rps);
  check(p.max_steps >= 1, "max_steps", p.max_steps);
  // ε_k in scaled units: the scaling is affine, so the tolerance maps by its slope.
  Eigen::VectorXd tol_si(kGoalDim);
  tol_si << p.position_tolerance_m, p.position_tolerance_m, p.velocity_tolerance_mps, p.velocity_tolerance_mps,
      p.angle_tolerance_rad, p.angular_rate_tolerance_rps;
  const Eigen::VectorXd tol = (scaled_goal(tol_si) - scaled_goal(Eigen::VectorXd::Zero(kGoalDim))).cwiseAbs();
  spec_.feature_dim = LunarFeatures::kDim;
  spec_.goal_dim = kGoalDim;
  spec_.obs_dim = kObsDim;
  spec_.action_dim = 2;
  spec_.goal_is_terminal = true;
  spec_.reward = [tol](const Eigen::Ref<const Eigen::VectorXd>& a, const Eigen::Ref<const Eigen::VectorXd>& g) {
    return ((a - g).cwiseAbs().array() < tol.array()).all() ? 1.0 : 0.0;  // eq. 6.1
  };
  spec_.observe = [](const Eigen::Ref<const Eigen::VectorXd>& f, const Eigen::Ref<const Eigen::VectorXd>& g,
                     Eigen::Ref<Eigen::VectorXd> obs) {
    const Eigen::Matrix<double, LunarLander::kObsDim, 1> s = LunarLander::observation(f);
    obs.head<LunarLander::kObsDim>() = s;
    obs.tail<kGoalDim>() = s.head<kGoalDim>() - g;
  };
}

EpisodeStart LunarGoal::sample_start(std::mt19937_64& rng, double) {
  EpisodeStart start = lander_.sample_start(rng, -1.0);
  std::uniform_real_distribution<double> x(kWidth / 2 - params_.goal_x_halfwidth_m,
                                           kWidth / 2 + params_.goal_x_halfwidth_m);
  std::uniform_real_distribution<double> y(params_.goal_y_min_m, params_.goal_y_max_m);
  Eigen::VectorXd si = Eigen::VectorXd::Zero(kGoalDim);
  si[0] = x(rng);
  si[1] = y(rng);
  start.goal = scaled_goal(si);
  return start;
}

void LunarGoal::reset(const EpisodeStart& start) {
  if (start.goal.size() != kGoalDim) {
    throw std::invalid_argument("LunarGoal: a start's goal has 6 measures, got " + std::to_string(start.goal.size()));
  }
  lander_.reset(start);
  goal_ = start.goal;
}

StepStatus LunarGoal::step(const Eigen::VectorXd& action) {
  // The reference's terminal states (a crash, off screen, at rest) end the episode, without its rewards.
  return lander_.step(action) == StepStatus::kTerminal ? StepStatus::kTerminal : StepStatus::kRunning;
}

Eigen::VectorXd LunarGoal::demonstrator_action() {
  // The reference heuristic's PD (lunar_lander.py `heuristic`), aimed at the goal instead of the pad.
  const Eigen::Matrix<double, LunarLander::kObsDim, 1> s = LunarLander::observation(lander_.features());
  const double angle_targ = std::clamp((s[0] - goal_[0]) * 0.5 + (s[2] - goal_[2]) * 1.0, -0.4, 0.4);
  const double angle_todo = (angle_targ - s[4]) * 0.5 - s[5] * 1.0;
  const double hover_todo = (goal_[1] - s[1]) * 0.5 - (s[3] - goal_[3]) * 0.5;
  // The heuristic's main command is hover_todo·20 − 1 (off until well below the target: it is
  // made to descend); hovering needs ≈ 57 % throttle, a = 0.14, so that is the feed-forward here.
  return Eigen::Vector2d(std::clamp(0.14 + hover_todo * 20, -1.0, 1.0), std::clamp(-angle_todo * 20, -1.0, 1.0));
}

}  // namespace perch::training::reference
