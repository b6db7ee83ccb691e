#include "policy/network.h"

#include <gtest/gtest.h>

#include "gradient_check.h"
#include "malloc_counter.h"
#include "policy/adam.h"
#include "policy/architectures.h"

namespace perch::policy {
namespace {

PolicyDims small_dims(bool recurrent) {
  PolicyDims d;
  d.goal_dim = 3;
  d.obs_dim = 4;
  d.act_dim = 2;
  d.privileged_dim = 2;
  d.hidden = 6;
  d.window = recurrent ? 5 : 1;
  d.recurrent = recurrent;
  return d;
}

// Whole-network check: parameters through backward(), the late input through
// backward_late_input(), for L = Σ w ∘ y.
void check_network_gradients(const NetworkSpec& spec, std::uint64_t seed) {
  constexpr int kBatch = 3;
  Network<double> net(spec, kBatch);
  std::mt19937_64 rng(seed);
  net.init(rng);
  // Larger head weights than the ±3e-3 init so every layer's gradient is well above round-off.
  net.mutable_params() += testing::random_matrix(static_cast<int>(net.params().size()), 1, rng, 0.3);
  Mat<double> x = testing::random_matrix(spec.step_input_dim, spec.window * kBatch, rng);
  Mat<double> late = testing::random_matrix(spec.late_input_dim, kBatch, rng);
  const Mat<double> w = testing::random_matrix(spec.output_dim, kBatch, rng);
  Mat<double> y(spec.output_dim, kBatch), d_late(spec.late_input_dim, kBatch);
  auto loss = [&] {
    net.forward(x, late, kBatch, y);
    return (w.array() * y.array()).sum();
  };
  loss();
  net.zero_grads();
  net.backward(w);
  const Vec<double> g_analytic = net.grads();
  const Vec<double> num_p = testing::numeric_gradient(net.mutable_params().data(), net.params().size(), loss);
  EXPECT_LT(testing::relative_error(g_analytic, num_p), testing::kTolerance);
  if (spec.late_input_dim > 0) {
    loss();
    net.zero_grads();
    net.backward_late_input(w, d_late);
    EXPECT_EQ(net.grads().norm(), 0.0);  // input-only backward leaves parameters alone
    const Vec<double> d_late_analytic = d_late.reshaped();
    const Vec<double> num_l = testing::numeric_gradient(late.data(), late.size(), loss);
    EXPECT_LT(testing::relative_error(d_late_analytic, num_l), testing::kTolerance);
  }
}

TEST(Network, RecurrentActorGradients) { check_network_gradients(actor_spec(small_dims(true)), 20); }
TEST(Network, RecurrentCriticGradients) { check_network_gradients(critic_spec(small_dims(true)), 21); }
TEST(Network, MlpActorGradients) { check_network_gradients(actor_spec(small_dims(false)), 22); }
TEST(Network, MlpCriticGradients) { check_network_gradients(critic_spec(small_dims(false)), 23); }
TEST(Network, MlpCriticWithTheActionAtItsInputGradients) {
  PolicyDims d = small_dims(false);
  d.critic_action_at_input = true;
  check_network_gradients(critic_spec(d), 24);
}

// With the action at the input the critic is an MLP on [x; a]: the same numbers as a network
// whose per-step input is [x; a] and that has no late input (the same parameter layout). And
// the actor step's pattern — one forward_trunk, forward_head for a_data, then for π(s), then dQ/da
// — gives what a fresh network run on π(s) alone gives.
TEST(Network, ActionAtTheInputIsAnMlpOnStateAndAction) {
  PolicyDims d = small_dims(false);
  d.critic_action_at_input = true;
  const NetworkSpec spec = critic_spec(d);
  EXPECT_TRUE(spec.late_at_input);
  NetworkSpec joined = spec;
  joined.step_input_dim = spec.step_input_dim + spec.late_input_dim;
  joined.late_input_dim = 0;
  joined.late_at_input = false;
  constexpr int kBatch = 4;
  Network<double> net(spec, kBatch), fresh(spec, kBatch), reference(joined, kBatch);
  std::mt19937_64 rng(31);
  net.init(rng);
  net.mutable_params() += testing::random_matrix(static_cast<int>(net.params().size()), 1, rng, 0.3);
  fresh.copy_params_from(net);
  reference.set_params(net.params());
  const Mat<double> x = testing::random_matrix(spec.step_input_dim, kBatch, rng);
  const Mat<double> a1 = testing::random_matrix(spec.late_input_dim, kBatch, rng);
  const Mat<double> a2 = testing::random_matrix(spec.late_input_dim, kBatch, rng);
  Mat<double> y1(1, kBatch), y2(1, kBatch), z2(1, kBatch), r1(1, kBatch), r2(1, kBatch);
  Mat<double> x1(joined.step_input_dim, kBatch), x2(joined.step_input_dim, kBatch);
  x1 << x, a1;
  x2 << x, a2;
  const Mat<double> none(0, kBatch), dy = Mat<double>::Ones(1, kBatch);
  reference.forward(x1, none, kBatch, r1);
  reference.forward(x2, none, kBatch, r2);
  net.forward_trunk(x, kBatch);
  net.forward_head(a1, y1);
  net.forward_head(a2, y2);
  EXPECT_LT((y1 - r1).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((y2 - r2).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_GT((y1 - y2).cwiseAbs().maxCoeff(), 1e-6);  // the action reaches the output
  Mat<double> d_net(spec.late_input_dim, kBatch), d_fresh(spec.late_input_dim, kBatch);
  net.backward_late_input(dy, d_net);
  fresh.forward(x, a2, kBatch, z2);
  fresh.backward_late_input(dy, d_fresh);
  EXPECT_EQ(d_net, d_fresh);  // of the last head pass, a2
  Mat<double> d_a1(spec.late_input_dim, kBatch);
  fresh.forward(x, a1, kBatch, z2);
  fresh.backward_late_input(dy, d_a1);
  EXPECT_GT((d_a1 - d_net).cwiseAbs().maxCoeff(), 1e-9);  // dQ/da depends on a
}

// LayerNorm (which critic_spec never turns on) on the at-input path too.
TEST(Network, ActionAtTheInputWithLayerNormAndATanhHeadGradients) {
  PolicyDims d = small_dims(false);
  d.critic_action_at_input = true;
  NetworkSpec spec = critic_spec(d);
  spec.layer_norm = true;
  spec.head = Head::kTanh;
  spec.output_dim = 2;
  check_network_gradients(spec, 25);
}

// The reference suite's two-layer MLPs (SB3's net_arch [400, 300]): hidden, then last_hidden.
PolicyDims two_layer_dims() {
  PolicyDims d = small_dims(false);
  d.layers = 2;
  d.hidden = 7;
  d.last_hidden = 5;
  return d;
}

TEST(Network, TwoLayerActorAndCriticGradients) {
  PolicyDims d = two_layer_dims();
  check_network_gradients(actor_spec(d), 26);   // with LayerNorm and the tanh head
  check_network_gradients(critic_spec(d), 27);  // the action after the first layer
  d.critic_action_at_input = true;
  check_network_gradients(critic_spec(d), 28);  // the action at the input
}

TEST(Network, TwoLayersAreFcHiddenThenFcLastHidden) {
  PolicyDims d = two_layer_dims();
  d.critic_action_at_input = true;
  const NetworkSpec spec = critic_spec(d);
  EXPECT_EQ(hidden_widths(spec), (std::vector<int>{7, 5}));
  EXPECT_EQ(hidden_widths(critic_spec(small_dims(false))), (std::vector<int>{6, 6, 6}));
  Network<double> net(spec, 2);
  // Layer 1 W (7 × in) b; layer 3 W (5 × 7) b; head W (1 × 5) b: each tensor starts at a multiple of 16.
  const auto padded = [](int n) { return (n + 15) / 16 * 16; };
  const int in = spec.step_input_dim + spec.late_input_dim;
  EXPECT_EQ(net.params().size(), padded(7 * in) + padded(7) + padded(5 * 7) + padded(5) + padded(5) + 1);
  // Q = w_h · relu(W3 · relu(W1 [x; a] + b1) + b3) + b_h, written out.
  std::mt19937_64 rng(9);
  net.init(rng);
  net.mutable_params() += testing::random_matrix(static_cast<int>(net.params().size()), 1, rng, 0.3);
  const Mat<double> x = testing::random_matrix(spec.step_input_dim, 2, rng);
  const Mat<double> a = testing::random_matrix(spec.late_input_dim, 2, rng);
  Mat<double> y(1, 2);
  net.forward(x, a, 2, y);
  const Vec<double>& p = net.params();
  int at = 0;
  auto take = [&](int rows, int cols) {
    Mat<double> m = Eigen::Map<const Mat<double>>(p.data() + at, rows, cols);
    at += padded(rows * cols);
    return m;
  };
  const Mat<double> W1 = take(7, in), b1 = take(7, 1), W3 = take(5, 7), b3 = take(5, 1), Wh = take(1, 5),
                    bh = take(1, 1);
  Mat<double> xa(in, 2);
  xa << x, a;
  const Mat<double> h1 = ((W1 * xa).colwise() + b1.col(0)).cwiseMax(0.0);
  const Mat<double> h3 = ((W3 * h1).colwise() + b3.col(0)).cwiseMax(0.0);
  const Mat<double> q = (Wh * h3).colwise() + bh.col(0);
  EXPECT_LT((q - y).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Network, TwoLayersOnlyForAnMlp) {
  PolicyDims d = small_dims(true);
  d.layers = 2;
  try {
    (void)actor_spec(d);
    FAIL() << "accepted layers 2 for the LSTM";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("layers"), std::string::npos) << e.what();
  }
  NetworkSpec spec = actor_spec(small_dims(false));
  for (int layers : {1, 4}) {
    spec.layers = layers;
    try {
      Network<float> net(spec, 1);
      FAIL() << "accepted layers " << layers;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("layers must be 2 or 3, got " + std::to_string(layers)), std::string::npos)
          << e.what();
    }
  }
}

TEST(Network, ActionAtTheInputOnlyForAnMlpWithALateInput) {
  NetworkSpec spec = critic_spec(small_dims(true));
  spec.late_at_input = true;
  for (const NetworkSpec& bad : {spec, [] {
                                   NetworkSpec a = actor_spec(small_dims(false));
                                   a.late_at_input = true;  // an actor has no late input
                                   return a;
                                 }()}) {
    try {
      Network<float> net(bad, 1);
      FAIL() << "accepted late_at_input";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("late_at_input"), std::string::npos) << e.what();
    }
  }
}

TEST(Network, InitIsDeterministicInTheSeed) {
  const NetworkSpec spec = actor_spec(small_dims(true));
  Network<float> a(spec, 2), b(spec, 2), c(spec, 2);
  std::mt19937_64 r1(42), r2(42), r3(43);
  a.init(r1);
  b.init(r2);
  c.init(r3);
  EXPECT_EQ(a.params(), b.params());
  EXPECT_NE(a.params(), c.params());
}

TEST(Network, RejectsBadSpecNamingTheField) {
  NetworkSpec spec = actor_spec(small_dims(false));
  spec.window = 4;  // an MLP with a window
  try {
    Network<float> net(spec, 1);
    FAIL() << "accepted window 4 for an MLP";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("window"), std::string::npos) << e.what();
  }
}

TEST(Network, ForwardAndBackwardDoNotAllocate) {
  if (!testing::kCountsAllocations) GTEST_SKIP() << "AddressSanitizer owns malloc: allocations not counted";
  for (int variant : {0, 1, 2, 3}) {
    const bool recurrent = variant == 1;
    PolicyDims d = small_dims(recurrent);
    d.critic_action_at_input = variant == 2;
    if (variant == 3) {  // two layers, 128 then 96
      d.layers = 2;
      d.last_hidden = 96;
    }
    d.hidden = 128;
    d.window = recurrent ? 8 : 1;
    const NetworkSpec spec = critic_spec(d);
    constexpr int kBatch = 384;
    Network<float> net(spec, kBatch);
    std::mt19937_64 rng(5);
    net.init(rng);
    const Mat<float> x = Mat<float>::Random(spec.step_input_dim, spec.window * kBatch);
    const Mat<float> late = Mat<float>::Random(spec.late_input_dim, kBatch);
    Mat<float> y(1, kBatch), dy = Mat<float>::Ones(1, kBatch), d_late(spec.late_input_dim, kBatch);
    net.forward(x, late, kBatch, y);  // warm-up (lazy statics)
    const long allocations = testing::count_allocations([&] {
      net.forward(x, late, kBatch, y);
      net.backward(dy);
      net.backward_late_input(dy, d_late);
      net.forward(x.leftCols(spec.window * 100), late.leftCols(100), 100, y.leftCols(100));
    });
    EXPECT_EQ(allocations, 0) << "variant " << variant;
  }
}

TEST(Network, MlpFitsRegressionTarget) {
  // Smoke: y = sin(x0) · cos(x1) on 256 points; Adam should cut the mean squared error 100×.
  NetworkSpec spec;
  spec.step_input_dim = 2;
  spec.hidden = 32;
  spec.output_dim = 1;
  constexpr int kBatch = 256;
  Network<float> net(spec, kBatch);
  std::mt19937_64 rng(7);
  net.init(rng);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f);
  Mat<float> x(2, kBatch), target(1, kBatch);
  for (int i = 0; i < kBatch; ++i) {
    x(0, i) = u(rng);
    x(1, i) = u(rng);
    target(0, i) = std::sin(x(0, i)) * std::cos(x(1, i));
  }
  Adam<float> adam(AdamConfig{.learning_rate = 3e-3}, net.params().size());
  const Mat<float> none(0, kBatch);
  Mat<float> y(1, kBatch), dy(1, kBatch);
  auto mse = [&] {
    net.forward(x, none, kBatch, y);
    return (y - target).squaredNorm() / kBatch;
  };
  const float initial = mse();
  for (int step = 0; step < 3000; ++step) {
    mse();
    dy = 2.0f * (y - target) / kBatch;
    net.zero_grads();
    net.backward(dy);
    adam.step(net.mutable_params(), net.grads());
  }
  EXPECT_LT(mse(), initial / 100.0f) << "initial " << initial;
}

}  // namespace
}  // namespace perch::policy
