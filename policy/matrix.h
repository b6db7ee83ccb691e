#pragma once
// Matrix conventions shared by every layer: float32 (or double for the gradient checks), Eigen
// column-major, shape (features × batch) — one column per sample. Recurrent windows of T steps are
// stored time-major: T column blocks of width B, block t holds step t of every sample.

#include <cstdint>

#include <Eigen/Core>

namespace perch::policy {

template <class S>
using Mat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
template <class S>
using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;
/// Read-only view of a matrix or of a block with unit inner stride (column ranges, row ranges).
template <class S>
using CRef = Eigen::Ref<const Mat<S>>;
/// Writable view of a matrix or block with unit inner stride.
template <class S>
using MRef = Eigen::Ref<Mat<S>>;
template <class S>
using MatMap = Eigen::Map<Mat<S>>;
template <class S>
using VecMap = Eigen::Map<Vec<S>>;

/// FLOPs of a dense product (m × k) · (k × n): one multiply and one add per term.
constexpr std::uint64_t gemm_flops(std::int64_t m, std::int64_t k, std::int64_t n) {
  return static_cast<std::uint64_t>(2 * m * k * n);
}

}  // namespace perch::policy
