#pragma once
// Hyperbolic tangent, elementwise: y = tanh(x) (the actor's bounded head, Fig. B.1).

#include "policy/matrix.h"

namespace perch::policy {

template <class S>
struct Tanh {
  /// y = tanh(x); y may alias x.
  static void forward(CRef<S> x, MRef<S> y) { y = x.array().tanh(); }
  /// dx = dy ∘ (1 − y²), from the layer's output y; dx may alias dy.
  static void backward(CRef<S> y, CRef<S> dy, MRef<S> dx) { dx = dy.array() * (S(1) - y.array().square()); }
};

}  // namespace perch::policy
