#include "policy/tanh.h"

#include <cmath>

#include <gtest/gtest.h>

#include "gradient_check.h"

namespace perch::policy {
namespace {

TEST(Tanh, ForwardIsBounded) {
  Mat<double> x(1, 3);
  x << -30.0, 0.5, 30.0;
  Mat<double> y(1, 3);
  Tanh<double>::forward(x, y);
  EXPECT_DOUBLE_EQ(y(0, 1), std::tanh(0.5));
  EXPECT_GE(y(0, 0), -1.0);
  EXPECT_LE(y(0, 2), 1.0);
}

TEST(Tanh, GradientMatchesFiniteDifferences) {
  std::mt19937_64 rng(4);
  Mat<double> x = testing::random_matrix(6, 5, rng);
  const Mat<double> w = testing::random_matrix(6, 5, rng);
  Mat<double> y(6, 5), dx(6, 5);
  auto loss = [&] {
    Tanh<double>::forward(x, y);
    return (w.array() * y.array()).sum();
  };
  loss();
  Tanh<double>::backward(y, w, dx);
  const Vec<double> num = testing::numeric_gradient(x.data(), x.size(), loss);
  EXPECT_LT(testing::relative_error(dx.reshaped(), num), testing::kTolerance);
}

}  // namespace
}  // namespace perch::policy
