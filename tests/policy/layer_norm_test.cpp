#include "policy/layer_norm.h"

#include <gtest/gtest.h>

#include "gradient_check.h"

namespace perch::policy {
namespace {

struct LnFixture {
  LayerNorm<double> ln{7, 4};
  Vec<double> p, g;
  LnFixture() {
    ParameterLayout layout;
    ln.declare(layout);
    p = Vec<double>::Zero(layout.size());
    g = Vec<double>::Zero(layout.size());
    ln.bind(p.data(), g.data());
    ln.init();
  }
};

TEST(LayerNorm, NormalizesEachColumn) {
  LnFixture f;
  std::mt19937_64 rng(5);
  const Mat<double> x = testing::random_matrix(7, 4, rng, 3.0).array() + 2.0;
  Mat<double> y(7, 4);
  f.ln.forward(x, y);
  for (int c = 0; c < 4; ++c) {
    EXPECT_NEAR(y.col(c).mean(), 0.0, 1e-12);
    EXPECT_NEAR((y.col(c).array() - y.col(c).mean()).square().mean(), 1.0, 1e-4);  // ε = 1e-5
  }
}

TEST(LayerNorm, GradientsMatchFiniteDifferences) {
  LnFixture f;
  std::mt19937_64 rng(6);
  // Non-trivial gain and bias so their gradients are exercised too.
  f.p = testing::random_matrix(static_cast<int>(f.p.size()), 1, rng);
  Mat<double> x = testing::random_matrix(7, 4, rng);
  const Mat<double> w = testing::random_matrix(7, 4, rng);
  Mat<double> y(7, 4), dx(7, 4);
  auto loss = [&] {
    f.ln.forward(x, y);
    return (w.array() * y.array()).sum();
  };
  loss();
  f.ln.backward(w, dx);
  const Vec<double> dx_analytic = dx.reshaped();
  const Vec<double> g_analytic = f.g;
  const Vec<double> num_x = testing::numeric_gradient(x.data(), x.size(), loss);
  EXPECT_LT(testing::relative_error(dx_analytic, num_x), testing::kTolerance);
  const Vec<double> num_p = testing::numeric_gradient(f.p.data(), f.p.size(), loss);
  EXPECT_LT(testing::relative_error(g_analytic, num_p), testing::kTolerance);
}

TEST(LayerNorm, InputOnlyBackwardLeavesParameterGradientsAlone) {
  LnFixture f;
  std::mt19937_64 rng(7);
  const Mat<double> x = testing::random_matrix(7, 4, rng);
  const Mat<double> w = testing::random_matrix(7, 4, rng);
  Mat<double> y(7, 4), dx(7, 4);
  f.ln.forward(x, y);
  f.ln.backward(w, dx, false);
  EXPECT_EQ(f.g.norm(), 0.0);
  EXPECT_GT(dx.norm(), 0.0);
}

}  // namespace
}  // namespace perch::policy
