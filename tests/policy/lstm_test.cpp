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

TEST(Lstm, FirstStepMatchesHandComputedCell) {
  LstmFixture f(8);
  std::mt19937_64 rng(9);
  const Mat<double> x = testing::random_matrix(kIn, kSteps * kBatch, rng);
  Mat<double> h(kHidden, kSteps * kBatch);
  f.lstm.forward(x, kSteps, kBatch, h);
  // Step 0 from the zero state: c = i ∘ g, h = o ∘ tanh(c), gates from Wx x + b alone.
  const MatMap<double> Wx(f.p.data(), 4 * kHidden, kIn);
  ParameterLayout layout;
  Lstm<double> shape(kIn, kHidden, 1, 1);
  shape.declare(layout);
  const std::int64_t b_offset = layout.slots()[2].offset;
  const Eigen::Map<Vec<double>> b(f.p.data() + b_offset, 4 * kHidden);
  const Vec<double> z = Wx * x.col(0) + b;
  auto sig = [](double v) { return 1.0 / (1.0 + std::exp(-v)); };
  for (int k = 0; k < kHidden; ++k) {
    const double c = sig(z[k]) * std::tanh(z[2 * kHidden + k]);
    EXPECT_NEAR(h(k, 0), sig(z[3 * kHidden + k]) * std::tanh(c), 1e-14);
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
  f.lstm.backward(x, h, w, dx);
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
  Mat<double> w = Mat<double>::Zero(kHidden, kSteps * kBatch);
  w.rightCols(kBatch) = testing::random_matrix(kHidden, kBatch, rng);  // only h_T matters
  Mat<double> h(kHidden, kSteps * kBatch), dx(kIn, kSteps * kBatch);
  auto loss = [&] {
    f.lstm.forward(x, kSteps, kBatch, h);
    return (w.array() * h.array()).sum();
  };
  loss();
  f.lstm.backward(x, h, w, dx);
  const Vec<double> dx_analytic = dx.reshaped();
  const Vec<double> num_x = testing::numeric_gradient(x.data(), x.size(), loss);
  EXPECT_LT(testing::relative_error(dx_analytic, num_x), testing::kTolerance);
  EXPECT_GT(dx.leftCols(kBatch).norm(), 1e-6);  // step 0 influences h_T
}

}  // namespace
}  // namespace perch::policy
