#pragma once
// Long short-term memory layer (Hochreiter & Schmidhuber 1997, gates i, f, g, o) run over a window
// of T steps from a zero state, with backpropagation through time over the whole window
// (thesis eq. 5.1–5.8 use the hidden state h_T of such a window).
//
// Speed: W = [Wx Wh] is one tensor, so each step is one matrix product W·[x_t; h_{t−1}] with
// inner dimension in + H (256 for Fig. B.1), and the backward's W ᵀ·dz_t gives dx_t and dh_{t−1}
// together; the weight gradient is one product over all T·B columns after the sweep.

#include <random>

#include "policy/matrix.h"
#include "policy/parameter_layout.h"

namespace perch::policy {

template <class S>
class Lstm {
 public:
  /// in_dim: input features; hidden: state size; max_steps · max_batch bounds the workspace.
  Lstm(int in_dim, int hidden, int max_steps, int max_batch);

  int in_dim() const { return in_dim_; }
  int hidden() const { return hidden_; }

  /// Reserves W = [Wx Wh] (4H × (in + H)) and b (4H); gate row blocks in the order i, f, g, o.
  void declare(ParameterLayout& layout);
  void bind(S* values, S* grads);
  /// Uniform(−1/sqrt(H), 1/sqrt(H)) weights, zero biases except the forget gate's (1).
  void init(std::mt19937_64& rng);

  /// x: in × (steps·batch), time-major. Writes h_t of every step into h (hidden × steps·batch).
  /// Keeps the gates and cell states for backward.
  void forward(CRef<S> x, int steps, int batch, MRef<S> h);
  /// For the window of the last forward call: dh is dL/dh_t for every step
  /// (hidden × steps·batch), or for the last step only (hidden × batch: the loss sees h_T alone).
  /// Accumulates dW, db and writes dx = dL/dx (in × steps·batch).
  void backward(CRef<S> dh, MRef<S> dx);

  /// FLOPs of one forward over steps·batch columns (matrix products only).
  std::uint64_t forward_flops(int steps, int batch) const;
  /// FLOPs of one backward (weight gradients and input gradient).
  std::uint64_t backward_flops(int steps, int batch) const;

 private:
  int in_dim_, hidden_;
  int steps_ = 0, batch_ = 0;
  ParameterSlot w_slot_, b_slot_;
  MatMap<S> W_{nullptr, 0, 0}, b_{nullptr, 0, 0};
  MatMap<S> dW_{nullptr, 0, 0}, db_{nullptr, 0, 0};
  Mat<S> xh_;                 // (in + H) × T·B: block t = [x_t; h_{t−1}] (h_{−1} = 0)
  Mat<S> dxh_;                // (in + H) × B: Wᵀ dz_t
  Mat<S> gates_;              // 4H × T·B: activated gates i, f, g, o per step
  Mat<S> cell_;               // H × T·B: c_t
  Mat<S> tanh_c_;             // H × T·B: tanh(c_t)
  Mat<S> dz_;                 // 4H × T·B: dL/d(pre-activation gates)
  Mat<S> dh_next_, dc_next_;  // H × B: gradients flowing from step t+1 into step t
};

}  // namespace perch::policy
