#include "training/reference/pendulum.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace perch::training::reference {

double angle_normalize(double theta) {
  // Python's % takes the sign of the divisor: the result is in [0, 2π).
  const double two_pi = 2.0 * M_PI;
  double x = std::fmod(theta + M_PI, two_pi);
  if (x < 0.0) x += two_pi;
  return x - M_PI;
}

Pendulum::Pendulum(PendulumParams params) : params_(params) {
  spec_.feature_dim = 2;
  spec_.goal_dim = 0;
  spec_.obs_dim = 3;
  spec_.action_dim = 1;
  spec_.privileged_dim = 0;
  spec_.goal_is_terminal = false;
  // No goal: the episode's own reward is Episode::reward (has_step_reward), never relabelled.
  spec_.reward = [](const Eigen::Ref<const Eigen::VectorXd>&, const Eigen::Ref<const Eigen::VectorXd>&) { return 0.0; };
  spec_.observe = [](const Eigen::Ref<const Eigen::VectorXd>& f, const Eigen::Ref<const Eigen::VectorXd>&,
                     Eigen::Ref<Eigen::VectorXd> obs) { obs << std::cos(f[0]), std::sin(f[0]), f[1]; };
}

EpisodeStart Pendulum::sample_start(std::mt19937_64& rng, double) {
  std::uniform_real_distribution<double> theta(-M_PI, M_PI), theta_dot(-1.0, 1.0);
  EpisodeStart start;
  start.goal = Eigen::VectorXd(0);
  start.features = Eigen::Vector2d(theta(rng), theta_dot(rng));
  return start;
}

void Pendulum::reset(const EpisodeStart& start) {
  if (start.features.size() != 2) {
    throw std::invalid_argument("Pendulum: a start needs features [theta, theta_dot], got " +
                                std::to_string(start.features.size()) + " values");
  }
  theta_ = start.features[0];
  theta_dot_ = start.features[1];
  reward_ = 0.0;
}

StepStatus Pendulum::step(const Eigen::VectorXd& action) {
  const PendulumParams& p = params_;
  const double u = std::clamp(action[0], -1.0, 1.0) * p.max_torque;
  const double th = angle_normalize(theta_);
  reward_ = -(th * th + 0.1 * theta_dot_ * theta_dot_ + 0.001 * u * u);
  double thdot = theta_dot_ + (3.0 * p.g / (2.0 * p.l) * std::sin(theta_) + 3.0 / (p.m * p.l * p.l) * u) * p.dt;
  thdot = std::clamp(thdot, -p.max_speed, p.max_speed);
  theta_ += thdot * p.dt;
  theta_dot_ = thdot;
  return StepStatus::kRunning;
}

Eigen::VectorXd Pendulum::demonstrator_action() {
  const PendulumParams& p = params_;
  const double th = angle_normalize(theta_);
  // θ̈ = a_g sin θ + b u: energy E = θ̇²/2 + a_g (cos θ − 1) is 0 at rest upright, and
  // dE/dt = b u θ̇, so u ∝ −E θ̇ pumps it toward 0.
  const double a_g = 3.0 * p.g / (2.0 * p.l), b = 3.0 / (p.m * p.l * p.l);
  double u;
  if (std::cos(th) > 0.85) {
    // Near the top: cancel gravity and damp (a PD on θ).
    u = -(a_g * std::sin(th) + 12.0 * th + 4.0 * theta_dot_) / b;
  } else {
    const double energy = 0.5 * theta_dot_ * theta_dot_ + a_g * (std::cos(th) - 1.0);
    u = -2.0 * energy * theta_dot_;
    if (std::abs(theta_dot_) < 1e-3) u = p.max_torque;  // at rest hanging: kick
  }
  return Eigen::VectorXd::Constant(1, std::clamp(u / p.max_torque, -1.0, 1.0));
}

Eigen::VectorXd Pendulum::features() const { return Eigen::Vector2d(theta_, theta_dot_); }

}  // namespace perch::training::reference
