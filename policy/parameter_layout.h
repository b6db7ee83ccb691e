#pragma once
// All parameters of a network live in one contiguous vector (and its gradient in another of the
// same layout), so Adam, Polyak averaging, parameter noise, gradient clipping and weight files
// are single vector operations. Layers reserve their tensors here and then map views onto it.

#include <cstdint>
#include <vector>

#include "policy/matrix.h"

namespace perch::policy {

/// One tensor reserved in the flat parameter vector.
struct ParameterSlot {
  std::int64_t offset = 0;  ///< index of the first element in the flat vector
  int rows = 0;
  int cols = 0;
  bool perturbable = true;  ///< parameter-space noise applies (false for LayerNorm gain/bias)
};

class ParameterLayout {
 public:
  /// Reserves a rows × cols tensor; offsets are rounded up to 16 scalars (64 bytes for float)
  /// so every mapped tensor is aligned for AVX-512 loads.
  ParameterSlot reserve(int rows, int cols, bool perturbable) {
    constexpr std::int64_t kAlign = 16;
    size_ = (size_ + kAlign - 1) / kAlign * kAlign;
    ParameterSlot slot{size_, rows, cols, perturbable};
    size_ += static_cast<std::int64_t>(rows) * cols;
    slots_.push_back(slot);
    return slot;
  }
  /// Total length of the flat vector, padding included.
  std::int64_t size() const { return size_; }
  const std::vector<ParameterSlot>& slots() const { return slots_; }

 private:
  std::int64_t size_ = 0;
  std::vector<ParameterSlot> slots_;
};

/// Maps a slot of a flat vector as a matrix (placement-new rebinding is Eigen's documented idiom).
template <class S>
void bind_map(MatMap<S>& map, S* base, const ParameterSlot& slot) {
  new (&map) MatMap<S>(base + slot.offset, slot.rows, slot.cols);
}

}  // namespace perch::policy
