#pragma once
// Concatenation of inputs along the feature axis (rows). Because every matrix is
// (features × batch), concatenation writes each part into a row block of a preallocated matrix,
// and its backward is a row-block view of the gradient — no copy, nothing to store.

#include <initializer_list>

#include "policy/matrix.h"

namespace perch::policy {

/// out = [parts[0]; parts[1]; ...]; every part has out.cols() columns, rows add up to out.rows().
template <class S>
void concat_rows(std::initializer_list<CRef<S>> parts, MRef<S> out) {
  Eigen::Index row = 0;
  for (const auto& part : parts) {
    out.middleRows(row, part.rows()) = part;
    row += part.rows();
  }
}

/// Feeds a per-sample input (dim × m) to every step of a time-major window whose step blocks are
/// block_width columns wide: writes it into rows [row, row + dim) and columns
/// [t·block_width + col, t·block_width + col + m) for t = 0 … steps−1. (col and block_width let
/// two batches share one window: batch at col 0, demo batch at col = batch size.)
template <class S>
void broadcast_over_steps(CRef<S> per_sample, int steps, Eigen::Index block_width, Eigen::Index col, Eigen::Index row,
                          MRef<S> out) {
  const Eigen::Index m = per_sample.cols();
  for (int t = 0; t < steps; ++t) {
    out.block(row, t * block_width + col, per_sample.rows(), m) = per_sample;
  }
}

}  // namespace perch::policy
