#include "policy/relu.h"

#include <gtest/gtest.h>

#include "gradient_check.h"

namespace perch::policy {
namespace {

TEST(Relu, ForwardClampsNegatives) {
  Mat<double> x(1, 3);
  x << -1.5, 0.0, 2.0;
  Mat<double> y(1, 3);
  Relu<double>::forward(x, y);
  EXPECT_EQ(y(0, 0), 0.0);
  EXPECT_EQ(y(0, 1), 0.0);
  EXPECT_EQ(y(0, 2), 2.0);
}

TEST(Relu, GradientMatchesFiniteDifferences) {
  std::mt19937_64 rng(3);
  Mat<double> x = testing::random_matrix(6, 5, rng);
  const Mat<double> w = testing::random_matrix(6, 5, rng);
  Mat<double> y(6, 5), dx(6, 5);
  auto loss = [&] {
    Relu<double>::forward(x, y);
    return (w.array() * y.array()).sum();
  };
  loss();
  Relu<double>::backward(y, w, dx);
  const Vec<double> num = testing::numeric_gradient(x.data(), x.size(), loss);
  EXPECT_LT(testing::relative_error(dx.reshaped(), num), testing::kTolerance);
}

}  // namespace
}  // namespace perch::policy
