#include "policy/dense.h"

#include <gtest/gtest.h>

#include "gradient_check.h"

namespace perch::policy {
namespace {

using testing::kTolerance;

TEST(Dense, ForwardIsAffineMap) {
  ParameterLayout layout;
  Dense<double> d(3, 2);
  d.declare(layout);
  Vec<double> p = Vec<double>::Zero(layout.size()), g = Vec<double>::Zero(layout.size());
  d.bind(p.data(), g.data());
  std::mt19937_64 rng(1);
  d.init(rng, 1.0);
  Mat<double> x = testing::random_matrix(3, 4, rng);
  Mat<double> y(2, 4);
  d.forward(x, y);
  for (int c = 0; c < 4; ++c) {
    const Vec<double> expected = d.weight() * x.col(c) + d.bias().col(0);
    EXPECT_NEAR((y.col(c) - expected).norm(), 0.0, 1e-14);
  }
}

TEST(Dense, GradientsMatchFiniteDifferences) {
  ParameterLayout layout;
  Dense<double> d(5, 4);
  d.declare(layout);
  Vec<double> p = Vec<double>::Zero(layout.size()), g = Vec<double>::Zero(layout.size());
  d.bind(p.data(), g.data());
  std::mt19937_64 rng(2);
  d.init(rng, 1.0);
  Mat<double> x = testing::random_matrix(5, 3, rng);
  const Mat<double> w = testing::random_matrix(4, 3, rng);  // L = Σ w ∘ y
  Mat<double> y(4, 3), dx(5, 3);
  auto loss = [&] {
    d.forward(x, y);
    return (w.array() * y.array()).sum();
  };
  d.accumulate_grads(x, w);
  d.backward_input(w, dx);
  const Vec<double> num_p = testing::numeric_gradient(p.data(), p.size(), loss);
  EXPECT_LT(testing::relative_error(g, num_p), kTolerance);
  const Vec<double> num_x = testing::numeric_gradient(x.data(), x.size(), loss);
  EXPECT_LT(testing::relative_error(dx.reshaped(), num_x), kTolerance);
}

}  // namespace
}  // namespace perch::policy
