// LunarLanderContinuous on Box2D pinned to Gymnasium's lunar_lander.py: the start's statistics,
// a free fall and a main-engine burn by momentum, the leg contact flags, and the episode's end
// on a crash (−100) and at rest (+100).
#include "training/reference/lunar_lander.h"

#include <cmath>

#include <gtest/gtest.h>

#include "training/return_evaluation.h"

namespace perch::training::reference {
namespace {

constexpr double kFps = 50.0;
constexpr double kG = 10.0;

// Momentum of the three bodies (kg·m/s): the joints' impulses cancel, so only gravity and the
// engines change it.
Eigen::Vector2d momentum(const Eigen::VectorXd& f, double lander_mass, double leg_mass) {
  Eigen::Vector2d p = lander_mass * Eigen::Vector2d(f[LunarFeatures::kLander + 3], f[LunarFeatures::kLander + 4]);
  for (int at : {LunarFeatures::kLeft, LunarFeatures::kRight}) p += leg_mass * Eigen::Vector2d(f[at + 3], f[at + 4]);
  return p;
}

// Box2D's masses: the hull polygon (in SCALE units) at density 5, each leg a 4 × 16 box at density 1.
double hull_area() {
  const double v[6][2] = {{-14, 17}, {-17, 0}, {-17, -10}, {17, -10}, {17, 0}, {14, 17}};
  double a = 0.0;
  for (int i = 0; i < 6; ++i) a += v[i][0] * v[(i + 1) % 6][1] - v[(i + 1) % 6][0] * v[i][1];
  return std::abs(a) / 2.0 / (30.0 * 30.0);
}
constexpr double kLegMass = (4.0 / 30.0) * (16.0 / 30.0) * 1.0;

TEST(LunarLander, MassesAreTheReferenceBodies) {
  LunarLander env;
  std::mt19937_64 rng(1);
  env.reset(env.sample_start(rng, -1.0));
  EXPECT_NEAR(env.lander_mass(), 5.0 * hull_area(), 1e-5);
}

TEST(LunarLander, StartsFollowTheReferenceStatistics) {
  // The lander starts at the top centre, pushed by a force of up to 1000 N per axis for one step.
  LunarLander env;
  std::mt19937_64 rng(11);
  const int n = 300;
  double sum_x = 0.0, sum_y = 0.0, sum_vx2 = 0.0, max_vx = 0.0;
  for (int i = 0; i < n; ++i) {
    const EpisodeStart s = env.sample_start(rng, -1.0);
    const auto obs = LunarLander::observation(s.features);
    sum_x += obs[0];
    sum_y += obs[1];
    sum_vx2 += obs[2] * obs[2];
    max_vx = std::max(max_vx, std::abs(obs[2]));
    EXPECT_EQ(obs[6], 0.0);
    EXPECT_EQ(obs[7], 0.0);
    EXPECT_NEAR(obs[4], 0.0, 0.05);
    ASSERT_EQ(s.context.size(), LunarLander::kChunks + 1);
    for (int c = LunarLander::kChunks / 2 - 1; c <= LunarLander::kChunks / 2 + 1; ++c) {
      // The flat pad: Gymnasium smooths with 0.33 (not 1/3) · the three heights H/4.
      EXPECT_NEAR(s.context[c], 0.99 * 400.0 / 30.0 / 4.0, 1e-12);
    }
  }
  EXPECT_NEAR(sum_x / n, 0.0, 0.01);
  EXPECT_NEAR(sum_y / n, 1.41, 0.02);  // (H − (H/4 + 18/30)) / (H/2), less one step of fall
  // One step of a uniform push: Δv = F dt / m on the lander (the joints share some with the legs).
  const double m = 5.0 * hull_area(), scale_vx = (600.0 / 30.0 / 2.0) / kFps;
  const double bound = 1000.0 / kFps / m * scale_vx;
  EXPECT_LT(max_vx, bound);
  EXPECT_GT(std::sqrt(sum_vx2 / n), 0.3 * bound);
}

TEST(LunarLander, ResetPutsTheBodiesInTheRecordedState) {
  LunarLander env;
  std::mt19937_64 rng(2);
  const EpisodeStart s = env.sample_start(rng, -1.0);
  env.reset(s);
  EXPECT_TRUE(env.features().isApprox(s.features, 1e-6));
}

TEST(LunarLander, FreeFallChangesMomentumByGravityOnly) {
  LunarLander env;
  std::mt19937_64 rng(3);
  env.reset(env.sample_start(rng, -1.0));
  const double m = env.lander_mass(), total = m + 2 * kLegMass;
  const Eigen::Vector2d p0 = momentum(env.features(), m, kLegMass);
  const int steps = 20;
  for (int t = 0; t < steps; ++t) ASSERT_EQ(env.step(Eigen::Vector2d(-1.0, 0.0)), StepStatus::kRunning);
  const Eigen::Vector2d dp = momentum(env.features(), m, kLegMass) - p0;
  EXPECT_NEAR(dp.x(), 0.0, 1e-3);
  EXPECT_NEAR(dp.y(), -total * kG * steps / kFps, 1e-3 * total * kG * steps / kFps);
}

TEST(LunarLander, MainEngineImpulseIsWithinTheReferenceDispersion) {
  // Full throttle: the impulse is 13 · |offset| with the offset 4/30 + 2 d0, d0 ∈ [−1/30, 1/30].
  LunarLander env;
  std::mt19937_64 rng(4);
  env.reset(env.sample_start(rng, -1.0));
  const double m = env.lander_mass(), total = m + 2 * kLegMass;
  for (int t = 0; t < 10; ++t) {
    const Eigen::Vector2d p0 = momentum(env.features(), m, kLegMass);
    ASSERT_EQ(env.step(Eigen::Vector2d(1.0, 0.0)), StepStatus::kRunning);
    const double impulse = (momentum(env.features(), m, kLegMass) - p0).y() + total * kG / kFps;
    EXPECT_GT(impulse, 13.0 * (4.0 - 2.0) / 30.0 * 0.99);
    EXPECT_LT(impulse, 13.0 * (4.0 + 2.0) / 30.0 * 1.01 + 13.0 / 30.0);
  }
  // The fuel: −0.3 per step at full main throttle is part of the reward.
  EXPECT_LT(env.step_reward(), 100.0);
}

TEST(LunarLander, EngineOffFallsAndCrashesWithMinusHundred) {
  LunarLander env;
  std::mt19937_64 rng(5);
  env.reset(env.sample_start(rng, -1.0));
  StepStatus status = StepStatus::kRunning;
  int t = 0;
  for (; t < env.max_steps() && status == StepStatus::kRunning; ++t) status = env.step(Eigen::Vector2d(-1.0, 0.0));
  EXPECT_EQ(status, StepStatus::kTerminal);
  EXPECT_LT(t, 200);  // about 1.3 s of fall
  EXPECT_EQ(env.step_reward(), -100.0);
}

TEST(LunarLander, HeuristicLandsTouchesWithItsLegsAndComesToRest) {
  LunarLander env;
  std::mt19937_64 rng(6);
  int rested = 0;
  for (int episode = 0; episode < 5; ++episode) {
    env.reset(env.sample_start(rng, -1.0));
    bool touched = false;
    StepStatus status = StepStatus::kRunning;
    for (int t = 0; t < env.max_steps() && status == StepStatus::kRunning; ++t) {
      status = env.step(env.demonstrator_action());
      const auto obs = LunarLander::observation(env.features());
      touched = touched || obs[6] > 0.5 || obs[7] > 0.5;
    }
    EXPECT_TRUE(touched);
    if (status == StepStatus::kTerminal && env.step_reward() == 100.0) {
      ++rested;
      EXPECT_FALSE(env.awake());
    }
  }
  EXPECT_GE(rested, 4);
}

TEST(LunarLander, HeuristicScoresLikeTheReference) {
  // Gymnasium's heuristic lander solves the task (≥ 200 points is "solved").
  const ReturnStats r = evaluate_returns([] { return std::make_unique<LunarLander>(); }, nullptr, 20, 300, 2);
  EXPECT_GT(r.mean, 200.0);
}

TEST(LunarLander, BadStartsAreRefusedByName) {
  LunarLander env;
  EpisodeStart bad;
  bad.features = Eigen::VectorXd::Zero(LunarFeatures::kDim);
  bad.context = Eigen::VectorXd::Zero(3);
  EXPECT_THROW(env.reset(bad), std::invalid_argument);
  EXPECT_THROW((void)env.step(Eigen::Vector2d::Zero()), std::logic_error);
  EXPECT_THROW(LunarLander(LunarLanderParams{-13.0, 1000}), std::invalid_argument);
}

}  // namespace
}  // namespace perch::training::reference
