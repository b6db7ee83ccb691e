#pragma once
// Layer normalization (Ba et al. 2016) over the features of each column:
// y = γ ∘ (x − mean) / sqrt(var + ε) + β. In the actor it makes one parameter-noise scale
// meaningful for every layer (thesis Appendix B.2).

#include "policy/matrix.h"
#include "policy/parameter_layout.h"

namespace perch::policy {

template <class S>
class LayerNorm {
 public:
  /// dim: features; max_cols: the most columns one forward call will see (workspace size).
  LayerNorm(int dim, int max_cols, S epsilon = S(1e-5));

  int dim() const { return dim_; }
  void declare(ParameterLayout& layout);
  void bind(S* values, S* grads);
  /// γ = 1, β = 0.
  void init();

  /// y = LN(x); keeps x̂ and 1/σ per column for the backward pass. y must not alias x.
  void forward(CRef<S> x, MRef<S> y);
  /// dγ += Σ dy ∘ x̂, dβ += Σ dy, dx = (1/σ)(dx̂ − mean(dx̂) − x̂ ∘ mean(dx̂ ∘ x̂)) with dx̂ = γ ∘ dy,
  /// for the columns of the last forward call. dx may alias dy. With accumulate_params false the
  /// parameter gradients are left alone (gradient with respect to the input only).
  void backward(CRef<S> dy, MRef<S> dx, bool accumulate_params = true);

 private:
  int dim_;
  S epsilon_;
  ParameterSlot g_slot_, b_slot_;
  MatMap<S> gamma_{nullptr, 0, 0}, beta_{nullptr, 0, 0};
  MatMap<S> dgamma_{nullptr, 0, 0}, dbeta_{nullptr, 0, 0};
  Mat<S> xhat_;     // dim × max_cols
  Mat<S> inv_std_;  // 1 × max_cols
  Mat<S> stats_;    // 2 × max_cols: per-column means (workspace, so nothing allocates)
  Mat<S> dxhat_;    // dim × max_cols
  Eigen::Index cols_ = 0;
};

}  // namespace perch::policy
