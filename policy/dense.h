#pragma once
// Fully connected layer y = W x + b on (features × batch) matrices.

#include <random>

#include "policy/matrix.h"
#include "policy/parameter_layout.h"

namespace perch::policy {

template <class S>
class Dense {
 public:
  Dense(int in_dim, int out_dim);

  int in_dim() const { return in_dim_; }
  int out_dim() const { return out_dim_; }

  /// Reserves W (out × in) and b (out) in the network's flat parameter vector.
  void declare(ParameterLayout& layout);
  /// Maps W, b and their gradients onto the flat vectors (after the network allocated them).
  void bind(S* values, S* grads);
  /// Uniform(−r, r) weights and biases with r = scale / sqrt(in) (PyTorch's default for scale 1).
  void init(std::mt19937_64& rng, S scale);

  /// y = W x + b. x: in × N, y: out × N (preallocated).
  void forward(CRef<S> x, MRef<S> y) const;
  /// dW += dy xᵀ, db += Σ_cols dy.
  void accumulate_grads(CRef<S> x, CRef<S> dy);
  /// dx = Wᵀ dy.
  void backward_input(CRef<S> dy, MRef<S> dx) const;

  const MatMap<S>& weight() const { return W_; }
  const MatMap<S>& bias() const { return b_; }

 private:
  int in_dim_;
  int out_dim_;
  ParameterSlot w_slot_, b_slot_;
  MatMap<S> W_{nullptr, 0, 0}, b_{nullptr, 0, 0};
  MatMap<S> dW_{nullptr, 0, 0}, db_{nullptr, 0, 0};
};

}  // namespace perch::policy
