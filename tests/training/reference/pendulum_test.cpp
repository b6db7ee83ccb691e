// Pendulum-v1 pinned to Gymnasium's definition (pendulum.py): the next state and reward of known
// states and actions, computed from the reference's formula in double precision (Python floats).
#include "training/reference/pendulum.h"

#include <cmath>

#include <gtest/gtest.h>

#include "training/return_evaluation.h"

namespace perch::training::reference {
namespace {

struct Pin {
  double theta, theta_dot, torque;            // state and torque u (N·m)
  double next_theta, next_theta_dot, reward;  // Gymnasium's step
};

// From the reference's step(): (1, 0.5, 0.6) is plain; (4, 7.9, 2) wraps θ in the cost and clips
// θ̇ at max_speed; (−3, −2, −1) is near the bottom.
constexpr Pin kPins[] = {
    {1.0, 0.5, 0.6, 1.0610551619302961, 1.2211032386059224, -1.0253599999999998},
    {4.0, 7.9, 2.0, 4.381619906425953, 7.632398128519054, -11.457935146920741},
    {-3.0, -2.0, -1.0, -3.112792000302245, -2.2558400060449, -9.401},
};

TEST(Pendulum, StepMatchesTheReferenceDefinition) {
  Pendulum env;
  for (const Pin& p : kPins) {
    EpisodeStart start;
    start.features = Eigen::Vector2d(p.theta, p.theta_dot);
    env.reset(start);
    EXPECT_EQ(env.step(Eigen::VectorXd::Constant(1, p.torque / env.params().max_torque)), StepStatus::kRunning);
    EXPECT_NEAR(env.features()[0], p.next_theta, 1e-12);
    EXPECT_NEAR(env.features()[1], p.next_theta_dot, 1e-12);
    EXPECT_NEAR(env.step_reward(), p.reward, 1e-12);
  }
}

TEST(Pendulum, TorqueIsClippedToMaxTorque) {
  Pendulum a, b;
  EpisodeStart start;
  start.features = Eigen::Vector2d(0.3, 0.0);
  a.reset(start);
  b.reset(start);
  (void)a.step(Eigen::VectorXd::Constant(1, 1.0));
  (void)b.step(Eigen::VectorXd::Constant(1, 5.0));
  EXPECT_EQ(a.features(), b.features());
  EXPECT_EQ(a.step_reward(), b.step_reward());
}

TEST(Pendulum, AngleNormalizeIsPythonModulo) {
  EXPECT_NEAR(angle_normalize(4.0), -2.2831853071795862, 1e-15);
  EXPECT_NEAR(angle_normalize(-7.0), -0.7168146928204138, 1e-15);
  EXPECT_NEAR(angle_normalize(M_PI), -M_PI, 1e-15);  // [−π, π)
}

TEST(Pendulum, ObservationAndStartsFollowTheReference) {
  Pendulum env;
  EXPECT_EQ(env.spec().obs_dim, 3);
  EXPECT_EQ(env.spec().goal_dim, 0);
  EXPECT_EQ(env.max_steps(), 200);
  std::mt19937_64 rng(5);
  double max_theta = 0.0, max_theta_dot = 0.0;
  for (int i = 0; i < 2000; ++i) {
    const EpisodeStart s = env.sample_start(rng, -1.0);
    max_theta = std::max(max_theta, std::abs(s.features[0]));
    max_theta_dot = std::max(max_theta_dot, std::abs(s.features[1]));
  }
  EXPECT_LE(max_theta, M_PI);
  EXPECT_GT(max_theta, 3.1);  // uniform over (−π, π)
  EXPECT_LE(max_theta_dot, 1.0);
  EXPECT_GT(max_theta_dot, 0.99);
  Eigen::VectorXd obs(3);
  env.spec().observe(Eigen::Vector2d(0.5, -1.5), Eigen::VectorXd(0), obs);
  EXPECT_DOUBLE_EQ(obs[0], std::cos(0.5));
  EXPECT_DOUBLE_EQ(obs[1], std::sin(0.5));
  EXPECT_DOUBLE_EQ(obs[2], -1.5);
}

TEST(Pendulum, DemonstratorSwingsUpAndBalances) {
  // The energy-pumping demonstrator against doing nothing, from the same starts: a real
  // swing-up returns far more (upright and still costs 0 per step; hanging costs π² per step).
  const auto make = [] { return std::make_unique<Pendulum>(); };
  const ReturnStats demo = evaluate_returns(make, nullptr, 20, 100);
  EXPECT_GT(demo.mean, -600.0);
  Pendulum env;
  std::mt19937_64 rng(3);
  env.reset(env.sample_start(rng, -1.0));
  for (int t = 0; t < 200; ++t) (void)env.step(env.demonstrator_action());
  EXPECT_LT(std::abs(angle_normalize(env.features()[0])), 0.05);  // upright at the end
  EXPECT_LT(std::abs(env.features()[1]), 0.05);
}

TEST(Pendulum, ResetNeedsTwoFeatures) {
  Pendulum env;
  EpisodeStart bad;
  bad.features = Eigen::VectorXd::Zero(3);
  EXPECT_THROW(env.reset(bad), std::invalid_argument);
}

}  // namespace
}  // namespace perch::training::reference
