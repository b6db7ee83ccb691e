#include "policy/lstm.h"

#include <gtest/gtest.h>

#include "gradient_check.h"

namespace perch::policy {
namespace {

constexpr int kIn = 5, kHidden = 4, kSteps = 6, kBatch = 3;

struct LstmFixture {
  Lstm<double> lstm{kIn, kHidden, kSteps, kBatch};
  Vec<double> p, g;
  explicit LstmFixture(std::uint64_t seed) {
    ParameterLayout layout;
    lstm.declare(layout);
    p = Vec<double>::Zero(layout.size());
    g = Vec<double>::Zero(layout.size());
    lstm.bind(p.data(), g.data());
    std::mt19937_64 rng(seed);
    lstm.init(rng);
  }
};

TEST(Lstm, FirstTwoStepsMatchHandComputedCell) {
  LstmFixture f(8);
  std::mt19937_64 rng(9);
  const Mat<double> x = testing::random_matrix(kIn, kSteps * kBatch, rng);
  Mat<double> h(kHidden, kSteps * kBatch);
  f.lstm.forward(x, kSteps, kBatch, h);
  // Tensors: W = [Wx Wh] (4H × (in + H)), then b (4H).
  ParameterLayout layout;
  Lstm<double> shape(kIn, kHidden, 1, 1);
  shape.declare(layout);
  const MatMap<double> W(f.p.data(), 4 * kHidden, kIn + kHidden);
  const Eigen::Map<Vec<double>> b(f.p.data() + layout.slots()[1].offset, 4 * kHidden);
  auto sig = [](double v) { return 1.0 / (1.0 + std::exp(-v)); };
  // Steps 0 and 1 of sample 0 by hand: z = Wx x_t + Wh h_{t−1} + b from h = c = 0;
  // c_t = f ∘ c_{t−1} + i ∘ g, h_t = o ∘ tanh(c_t).
  Vec<double> h_prev = Vec<double>::Zero(kHidden), c_prev = Vec<double>::Zero(kHidden);
  for (int t = 0; t < 2; ++t) {
    const Vec<double> z = W.leftCols(kIn) * x.col(t * kBatch) + W.rightCols(kHidden) * h_prev + b;
    Vec<double> h_t(kHidden), c_t(kHidden);
    for (int k = 0; k < kHidden; ++k) {
      c_t[k] = sig(z[kHidden + k]) * c_prev[k] + sig(z[k]) * std::tanh(z[2 * kHidden + k]);
      h_t[k] = sig(z[3 * kHidden + k]) * std::tanh(c_t[k]);
      EXPECT_NEAR(h(k, t * kBatch), h_t[k], 1e-14) << "step " << t << " unit " << k;
    }
    h_prev = h_t;
    c_prev = c_t;
  }
}

TEST(Lstm, BackpropThroughTimeMatchesFiniteDifferences) {
  LstmFixture f(10);
  std::mt19937_64 rng(11);
  Mat<double> x = testing::random_matrix(kIn, kSteps * kBatch, rng);
  // A loss on every step's output, so the gradient flows through all T steps.
  const Mat<double> w = testing::random_matrix(kHidden, kSteps * kBatch, rng);
  Mat<double> h(kHidden, kSteps * kBatch), dx(kIn, kSteps * kBatch);
  auto loss = [&] {
    f.lstm.forward(x, kSteps, kBatch, h);
    return (w.array() * h.array()).sum();
  };
  loss();
  f.lstm.backward(w, dx);
  const Vec<double> g_analytic = f.g;
  const Vec<double> dx_analytic = dx.reshaped();
  const Vec<double> num_p = testing::numeric_gradient(f.p.data(), f.p.size(), loss);
  EXPECT_LT(testing::relative_error(g_analytic, num_p), testing::kTolerance);
  const Vec<double> num_x = testing::numeric_gradient(x.data(), x.size(), loss);
  EXPECT_LT(testing::relative_error(dx_analytic, num_x), testing::kTolerance);
}

TEST(Lstm, GradientOfLastStepReachesFirstInput) {
  LstmFixture f(12);
  std::mt19937_64 rng(13);
  Mat<double> x = testing::random_matrix(kIn, kSteps * kBatch, rng);
  const Mat<double> w = testing::random_matrix(kHidden, kBatch, rng);  // only h_T matters
  Mat<double> h(kHidden, kSteps * kBatch), dx(kIn, kSteps * kBatch);
  auto loss = [&] {
    f.lstm.forward(x, kSteps, kBatch, h);
    return (w.array() * h.rightCols(kBatch).array()).sum();
  };
  loss();
  f.lstm.backward(w, dx);  // dh given for the last step only
  const Vec<double> g_analytic = f.g;
  const Vec<double> dx_analytic = dx.reshaped();
  const Vec<double> num_p = testing::numeric_gradient(f.p.data(), f.p.size(), loss);
  EXPECT_LT(testing::relative_error(g_analytic, num_p), testing::kTolerance);
  const Vec<double> num_x = testing::numeric_gradient(x.data(), x.size(), loss);
  EXPECT_LT(testing::relative_error(dx_analytic, num_x), testing::kTolerance);
  EXPECT_GT(dx.leftCols(kBatch).norm(), 1e-6);  // step 0 influences h_T
}

}  // namespace
}  // namespace perch::policy
