#pragma once
// Thread count of Eigen's matrix products (OpenMP inside Eigen; perch_policy is built with it).

namespace perch::policy {

/// Sets Eigen's thread count (≥ 1) and returns the count Eigen reports afterwards.
int set_threads(int threads);
/// Eigen's current thread count.
int threads();

}  // namespace perch::policy
