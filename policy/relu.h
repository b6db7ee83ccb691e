#pragma once
// Rectified linear unit, elementwise: y = max(x, 0).

#include "policy/matrix.h"

namespace perch::policy {

template <class S>
struct Relu {
  /// y = max(x, 0); y may alias x.
  static void forward(CRef<S> x, MRef<S> y) { y = x.cwiseMax(S(0)); }
  /// dx = dy ∘ 1{y > 0}, from the layer's output y; dx may alias dy.
  static void backward(CRef<S> y, CRef<S> dy, MRef<S> dx) { dx = (y.array() > S(0)).select(dy, S(0)); }
};

}  // namespace perch::policy
