// Tests of physics/observation_model: latency in steps, noise statistics, determinism.
#include "physics/observation_model.h"

#include <cmath>

#include <gtest/gtest.h>

namespace perch::physics {
namespace {

RigidBodyState at_height(double z) {
  RigidBodyState s;
  s.p_WB_W.z() = z;
  return s;
}

TEST(ObservationModel, DelaysByLatencySteps) {
  DynamicsParams mu;
  mu.latency_steps = 2;
  ObservationModel model;
  model.reset(mu, at_height(-1.0));
  std::mt19937_64 rng(1);
  // Steps 0, 1 return the initial state; step k ≥ 2 returns the truth of step k − 2.
  for (int k = 0; k < 6; ++k) {
    const RigidBodyState obs = model.observe(at_height(k), rng);
    EXPECT_EQ(obs.p_WB_W.z(), k < 2 ? -1.0 : k - 2.0) << k;
  }
}

TEST(ObservationModel, ZeroNoiseZeroLatencyIsTheTruth) {
  ObservationModel model;
  model.reset(DynamicsParams{}, at_height(0.0));
  std::mt19937_64 rng(1);
  RigidBodyState truth = at_height(3.0);
  truth.w_WB_B = Eigen::Vector3d(0.1, 0.2, 0.3);
  const RigidBodyState obs = model.observe(truth, rng);
  EXPECT_EQ(obs.p_WB_W, truth.p_WB_W);
  EXPECT_EQ(obs.w_WB_B, truth.w_WB_B);
  EXPECT_EQ(obs.q_WB.coeffs(), truth.q_WB.coeffs());
}

TEST(ObservationModel, NoiseHasTheRequestedStandardDeviation) {
  DynamicsParams mu;
  mu.position_noise_std_m = 0.01;
  mu.attitude_noise_std_rad = 0.02;
  ObservationModel model;
  model.reset(mu, RigidBodyState{});
  std::mt19937_64 rng(9);
  const int n = 20000;
  double sum_sq_p = 0.0, sum_sq_angle = 0.0;
  for (int i = 0; i < n; ++i) {
    const RigidBodyState obs = model.observe(RigidBodyState{}, rng);
    sum_sq_p += obs.p_WB_W.x() * obs.p_WB_W.x();
    const double angle = obs.q_WB.angularDistance(Eigen::Quaterniond::Identity());
    sum_sq_angle += angle * angle;
    ASSERT_NEAR(obs.q_WB.norm(), 1.0, 1e-12);
  }
  EXPECT_NEAR(std::sqrt(sum_sq_p / n), 0.01, 0.0005);
  // The rotation angle of a 3-D isotropic perturbation has E[θ²] = 3 σ².
  EXPECT_NEAR(std::sqrt(sum_sq_angle / n), 0.02 * std::sqrt(3.0), 0.001);
}

TEST(ObservationModel, SameSeedSameObservations) {
  DynamicsParams mu;
  mu.velocity_noise_std_mps = 0.05;
  ObservationModel a, b;
  a.reset(mu, RigidBodyState{});
  b.reset(mu, RigidBodyState{});
  std::mt19937_64 ra(4), rb(4);
  for (int i = 0; i < 100; ++i) {
    EXPECT_EQ(a.observe(RigidBodyState{}, ra).v_WB_W, b.observe(RigidBodyState{}, rb).v_WB_W);
  }
}

}  // namespace
}  // namespace perch::physics
