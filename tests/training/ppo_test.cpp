// The PPO learner: GAE against the recursion worked by hand and against discounted returns, the
// loss gradients (MLP and LSTM windows) against finite differences, and an update that moves the policy toward the
// actions with positive advantage.
#include "training/ppo.h"

#include <cmath>
#include <numeric>

#include <gtest/gtest.h>

namespace perch::training {
namespace {

policy::NetworkSpec tiny_spec(int in, int out, int window = 1) {
  policy::NetworkSpec s;
  s.step_input_dim = in;
  s.goal_dim = 0;
  s.hidden = 8;
  s.output_dim = out;
  s.window = window;
  s.recurrent = window > 1;
  s.head = policy::Head::kLinear;
  return s;
}

TEST(ComputeGae, MatchesTheRecursionWorkedByHand) {
  // Two envs interleaved (column t·2 + e). Env 0: V = 1, 2, 3, r = 1, 0, 2, done after step 1,
  // V(s_3) = 4, γ 0.9, λ 0.5:
  //   Â_2 = 2 + 0.9·4 − 3 = 2.6;  Â_1 = 0 − 2 = −2 (done: no bootstrap);  Â_0 = 1 + 0.9·2 − 1 + 0.45·(−2) = 0.9.
  PpoRollout r;
  r.resize(1, 1, 2, 3);
  r.value << 1, 0, 2, 0, 3, 0;
  r.reward << 1, 1, 0, 1, 2, 1;
  r.done << 0, 0, 1, 0, 0, 0;
  r.last_value << 4, 0;
  compute_gae(r, 0.9, 0.5);
  EXPECT_NEAR(r.advantage(0, 4), 2.6, 1e-6);
  EXPECT_NEAR(r.advantage(0, 2), -2.0, 1e-6);
  EXPECT_NEAR(r.advantage(0, 0), 0.9, 1e-6);
  EXPECT_NEAR(r.returns(0, 0), 0.9 + 1.0, 1e-6);
  // Env 1, V = 0 throughout: Â_t = discounted returns of r = 1 with λ-weights; Â_2 = 1,
  // Â_1 = 1 + 0.45·1 = 1.45, Â_0 = 1 + 0.45·1.45.
  EXPECT_NEAR(r.advantage(0, 5), 1.0, 1e-6);
  EXPECT_NEAR(r.advantage(0, 3), 1.45, 1e-6);
  EXPECT_NEAR(r.advantage(0, 1), 1.0 + 0.45 * 1.45, 1e-6);
}

TEST(ComputeGae, LambdaOneGivesTheDiscountedReturnPlusBootstrap) {
  PpoRollout r;
  r.resize(1, 1, 1, 4);
  r.value << 0.3, -0.2, 0.7, 0.1;
  r.reward << 1.0, -1.0, 0.5, 2.0;
  r.done.setZero();
  r.last_value << 3.0;
  const double g = 0.97;
  compute_gae(r, g, 1.0);
  const double R0 = 1.0 - g * 1.0 + g * g * 0.5 + g * g * g * 2.0 + g * g * g * g * 3.0;
  EXPECT_NEAR(r.returns(0, 0), R0, 1e-5);
  EXPECT_NEAR(r.advantage(0, 0), R0 - 0.3, 1e-5);
}

// A rollout of n samples of `ppo`'s own policy, with advantages of both signs.
PpoRollout sampled_rollout(Ppo& ppo, int n, std::mt19937_64& rng, int window = 1) {
  PpoRollout r;
  r.resize(3, 2, n, 1, window);
  std::normal_distribution<float> z(0.0f, 1.0f);
  for (Eigen::Index i = 0; i < r.input.size(); ++i) r.input.data()[i] = z(rng);
  Mat<float> a, lp, v;
  ppo.sample(r.input, rng, a, lp, v);
  r.action = a;
  r.log_prob = lp;
  r.value = v;
  for (int i = 0; i < n; ++i) {
    r.advantage(0, i) = z(rng);
    r.returns(0, i) = z(rng);
  }
  return r;
}

double loss_at(Ppo& ppo, const PpoRollout& r, const std::vector<Eigen::Index>& idx) {
  return ppo.loss_gradients(r, idx, 0, static_cast<int>(idx.size())).loss;
}

// The loss gradients of networks with this window (1: MLP; > 1: LSTM over the window) against
// central differences of the loss.
void check_loss_gradients(int window) {
  PpoConfig c;
  c.envs = 16;
  c.minibatch = 16;
  c.clip = 0.2;
  c.entropy_coef = 0.05;
  Ppo ppo(c, tiny_spec(3, 2, window), tiny_spec(3, 1, window), 5);
  std::mt19937_64 rng(9);
  const PpoRollout r = sampled_rollout(ppo, 16, rng, window);
  // Move the policy a little off the one that sampled, so the ratios are not all 1.
  ppo.set_log_std(Eigen::Vector2f(0.05f, -0.04f));
  std::vector<Eigen::Index> idx(16);
  std::iota(idx.begin(), idx.end(), 0);
  const PpoStats s = ppo.loss_gradients(r, idx, 0, 16);
  EXPECT_GT(s.approx_kl, 0.0);
  const Eigen::VectorXf g_actor = ppo.actor().grads(), g_value = ppo.value_net().grads();
  const Eigen::VectorXf g_std = ppo.log_std_grads();
  const float eps = 2e-3f;
  const auto check = [&](Eigen::Map<Eigen::VectorXf> p, const Eigen::VectorXf& g, const char* what) {
    // The coordinates with the largest gradients (far from ReLU kinks and float noise).
    std::vector<Eigen::Index> order(static_cast<std::size_t>(g.size()));
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](auto a, auto b) { return std::abs(g[a]) > std::abs(g[b]); });
    for (std::size_t k = 0; k < std::min<std::size_t>(6, order.size()); ++k) {
      const Eigen::Index i = order[k];
      const float keep = p[i];
      p[i] = keep + eps;
      const double up = loss_at(ppo, r, idx);
      p[i] = keep - eps;
      const double down = loss_at(ppo, r, idx);
      p[i] = keep;
      const double fd = (up - down) / (2 * eps);
      EXPECT_NEAR(g[i], fd, 0.03 * std::abs(fd) + 2e-4) << what << " parameter " << i;
    }
  };
  check(ppo.actor().mutable_params(), g_actor, "actor");
  check(ppo.value_net().mutable_params(), g_value, "value");
  Eigen::VectorXf ls = ppo.log_std();
  for (int k = 0; k < 2; ++k) {
    Eigen::VectorXf up = ls, down = ls;
    up[k] += eps;
    down[k] -= eps;
    ppo.set_log_std(up);
    const double lu = loss_at(ppo, r, idx);
    ppo.set_log_std(down);
    const double ld = loss_at(ppo, r, idx);
    ppo.set_log_std(ls);
    EXPECT_NEAR(g_std[k], (lu - ld) / (2 * eps), 0.03 * std::abs((lu - ld) / (2 * eps)) + 2e-4) << "log σ " << k;
  }
}

TEST(Ppo, LossGradientsMatchFiniteDifferences) { check_loss_gradients(1); }

TEST(Ppo, RecurrentLossGradientsMatchFiniteDifferences) { check_loss_gradients(3); }

TEST(Ppo, ClippedSamplesPassNoPolicyGradient) {
  // With ε tiny, every sample whose ratio moved in its advantage's favour is clipped. Make all
  // advantages positive and push log σ up: each ratio moves, and only those that fell below 1
  // may pull on the mean. With entropy off and value weight off, the policy loss is what remains.
  PpoConfig c;
  c.envs = 8;
  c.minibatch = 8;
  c.clip = 1e-6;
  c.entropy_coef = 0.0;
  c.value_coef = 0.0;
  c.normalize_advantage = false;
  Ppo ppo(c, tiny_spec(3, 2), tiny_spec(3, 1), 6);
  std::mt19937_64 rng(10);
  PpoRollout r = sampled_rollout(ppo, 8, rng);
  r.advantage.setOnes();
  // Make every new log-probability larger than the old: the ratio is > 1 + ε for all.
  r.log_prob.array() -= 1.0f;
  std::vector<Eigen::Index> idx(8);
  std::iota(idx.begin(), idx.end(), 0);
  (void)ppo.loss_gradients(r, idx, 0, 8);
  EXPECT_EQ(ppo.actor().grads().norm(), 0.0f);
  EXPECT_EQ(ppo.log_std_grads().norm(), 0.0f);
  // The same samples unclipped (ratio < 1: log π_old larger) do pull.
  r.log_prob.array() += 2.0f;
  (void)ppo.loss_gradients(r, idx, 0, 8);
  EXPECT_GT(ppo.actor().grads().norm(), 0.0f);
}

TEST(Ppo, UpdatesMoveTheMeanTowardActionsWithPositiveAdvantage) {
  PpoConfig c;
  c.envs = 64;
  c.minibatch = 64;
  c.epochs = 4;
  c.learning_rate = 3e-3;
  Ppo ppo(c, tiny_spec(3, 2), tiny_spec(3, 1), 7);
  std::mt19937_64 rng(11);
  const Mat<float> probe = Mat<float>::Zero(3, 1);
  const auto mean_action = [&] {
    Mat<float> a, lp, v;
    ppo.actor().forward(probe, Mat<float>(0, 1), 1, a = Mat<float>(2, 1));
    return a;
  };
  const float before = mean_action()(0, 0);
  for (int round = 0; round < 10; ++round) {
    PpoRollout r;
    r.resize(3, 2, 64, 1);
    r.input.setZero();
    Mat<float> a, lp, v;
    ppo.sample(r.input, rng, a, lp, v);
    r.action = a;
    r.log_prob = lp;
    r.value = v;
    for (int i = 0; i < 64; ++i) r.advantage(0, i) = a(0, i) > mean_action()(0, 0) ? 1.0f : -1.0f;
    r.returns = r.value;
    (void)ppo.update(r);
  }
  EXPECT_GT(mean_action()(0, 0), before + 0.3f);
}

TEST(Ppo, RefusesNetworksItCannotUse) {
  PpoConfig c;
  policy::NetworkSpec tanh_actor = tiny_spec(3, 2);
  tanh_actor.head = policy::Head::kTanh;
  EXPECT_THROW(Ppo(c, tanh_actor, tiny_spec(3, 1), 1), std::invalid_argument);
  EXPECT_THROW(Ppo(c, tiny_spec(3, 2), tiny_spec(3, 2), 1), std::invalid_argument);
  EXPECT_THROW(Ppo(c, tiny_spec(3, 2, 4), tiny_spec(3, 1, 2), 1), std::invalid_argument);  // windows differ
  c.clip = 0.0;
  EXPECT_THROW(Ppo(c, tiny_spec(3, 2), tiny_spec(3, 1), 1), std::invalid_argument);
}

}  // namespace
}  // namespace perch::training
