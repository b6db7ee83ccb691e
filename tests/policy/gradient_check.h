#pragma once
// Finite-difference gradient checks in double precision, shared by the policy tests.

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>

#include "policy/matrix.h"

namespace perch::policy::testing {

/// Central-difference step: truncation O(h²) and round-off O(ε/h) both stay near 1e-10.
inline constexpr double kStep = 1e-5;
/// Relative-error bound of the issue: ‖analytic − numeric‖ / max(‖analytic‖, ‖numeric‖).
inline constexpr double kTolerance = 1e-6;

/// Numeric gradient of loss() with respect to the n scalars at x (each perturbed in place).
inline Vec<double> numeric_gradient(double* x, Eigen::Index n, const std::function<double()>& loss) {
  Vec<double> g(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double saved = x[i];
    x[i] = saved + kStep;
    const double up = loss();
    x[i] = saved - kStep;
    const double down = loss();
    x[i] = saved;
    g[i] = (up - down) / (2 * kStep);
  }
  return g;
}

inline double relative_error(const Vec<double>& analytic, const Vec<double>& numeric) {
  const double scale = std::max(analytic.norm(), numeric.norm());
  if (scale == 0.0) return 0.0;
  return (analytic - numeric).norm() / scale;
}

inline Mat<double> random_matrix(int rows, int cols, std::mt19937_64& rng, double scale = 1.0) {
  std::normal_distribution<double> n(0.0, scale);
  Mat<double> m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = n(rng);
  return m;
}

}  // namespace perch::policy::testing
