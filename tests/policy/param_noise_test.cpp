#include "policy/param_noise.h"

#include <cmath>

#include <gtest/gtest.h>

#include "policy/architectures.h"

namespace perch::policy {
namespace {

NetworkSpec spec() {
  PolicyDims d;
  d.goal_dim = 3;
  d.obs_dim = 4;
  d.hidden = 64;
  d.window = 1;
  d.recurrent = false;
  return actor_spec(d);
}

TEST(ParamNoise, PerturbsWeightsWithSigmaButNotLayerNorm) {
  Network<double> actor(spec(), 1), noisy(spec(), 1);
  std::mt19937_64 rng(1);
  actor.init(rng);
  perturb(actor, 0.1, rng, noisy);
  double sum_sq = 0.0;
  std::int64_t count = 0;
  for (const ParameterSlot& s : actor.layout().slots()) {
    const auto n = static_cast<Eigen::Index>(s.rows) * s.cols;
    const auto diff = noisy.params().segment(s.offset, n) - actor.params().segment(s.offset, n);
    if (s.perturbable) {
      sum_sq += diff.squaredNorm();
      count += n;
    } else {
      EXPECT_EQ(diff.norm(), 0.0) << "LayerNorm tensor at " << s.offset << " was perturbed";
    }
  }
  EXPECT_GT(count, 5000);
  EXPECT_NEAR(std::sqrt(sum_sq / count), 0.1, 0.005);  // sample std of N(0, 0.1²)
}

TEST(ParamNoise, ActionDistanceIsEqB2) {
  Mat<double> a(2, 2), b(2, 2);
  a << 0, 0, 0, 0;
  b << 1, 1, 1, 1;
  EXPECT_DOUBLE_EQ(action_distance<double>(a, b), 1.0);
  b << 2, 0, 0, 0;
  EXPECT_DOUBLE_EQ(action_distance<double>(a, b), 1.0);  // sqrt(4 / 4)
}

TEST(ParamNoise, AdaptiveSigmaFollowsEqB1) {
  AdaptiveParamNoise noise(ParamNoiseConfig{.initial_sigma = 0.2, .delta = 0.2, .alpha = 1.01});
  noise.adapt(0.1);  // d ≤ δ: grow
  EXPECT_DOUBLE_EQ(noise.sigma(), 0.2 * 1.01);
  noise.adapt(0.2);  // d = δ: still grow
  EXPECT_DOUBLE_EQ(noise.sigma(), 0.2 * 1.01 * 1.01);
  noise.adapt(0.3);  // d > δ: shrink
  EXPECT_DOUBLE_EQ(noise.sigma(), 0.2 * 1.01 * 1.01 / 1.01);
}

TEST(ParamNoise, RejectsAlphaNotAboveOne) {
  EXPECT_THROW(AdaptiveParamNoise(ParamNoiseConfig{.alpha = 1.0}), std::invalid_argument);
}

}  // namespace
}  // namespace perch::policy
