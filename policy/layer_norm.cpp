#include "policy/layer_norm.h"

namespace perch::policy {

template <class S>
LayerNorm<S>::LayerNorm(int dim, int max_cols, S epsilon)
    : dim_(dim),
      epsilon_(epsilon),
      xhat_(dim, max_cols),
      inv_std_(1, max_cols),
      stats_(2, max_cols),
      dxhat_(dim, max_cols) {}

template <class S>
void LayerNorm<S>::declare(ParameterLayout& layout) {
  // Gain and bias are not perturbed by parameter noise (Plappert et al. 2018).
  g_slot_ = layout.reserve(dim_, 1, false);
  b_slot_ = layout.reserve(dim_, 1, false);
}

template <class S>
void LayerNorm<S>::bind(S* values, S* grads) {
  bind_map(gamma_, values, g_slot_);
  bind_map(beta_, values, b_slot_);
  bind_map(dgamma_, grads, g_slot_);
  bind_map(dbeta_, grads, b_slot_);
}

template <class S>
void LayerNorm<S>::init() {
  gamma_.setOnes();
  beta_.setZero();
}

template <class S>
void LayerNorm<S>::forward(CRef<S> x, MRef<S> y) {
  cols_ = x.cols();
  auto xhat = xhat_.leftCols(cols_);
  auto inv_std = inv_std_.leftCols(cols_);
  const S inv_n = S(1) / static_cast<S>(dim_);
  // Per column: centre, then scale by 1/sqrt(var + ε).
  auto mean = stats_.block(0, 0, 1, cols_);
  mean.noalias() = x.colwise().sum() * inv_n;
  xhat = x;
  xhat.rowwise() -= mean.row(0);
  inv_std = ((xhat.array().square().colwise().sum() * inv_n) + epsilon_).rsqrt().matrix();
  xhat.array().rowwise() *= inv_std.array().row(0);
  // y = γ ∘ x̂ + β.
  y = (xhat.array().colwise() * gamma_.array().col(0)).colwise() + beta_.array().col(0);
}

template <class S>
void LayerNorm<S>::backward(CRef<S> dy, MRef<S> dx, bool accumulate_params) {
  auto xhat = xhat_.leftCols(cols_);
  auto inv_std = inv_std_.leftCols(cols_);
  auto dxhat = dxhat_.leftCols(cols_);
  const S inv_n = S(1) / static_cast<S>(dim_);
  // Parameter gradients.
  if (accumulate_params) {
    dgamma_.col(0) += (dy.array() * xhat.array()).rowwise().sum().matrix();
    dbeta_.col(0) += dy.rowwise().sum();
  }
  // dx = (1/σ)(dx̂ − mean(dx̂) − x̂ ∘ mean(dx̂ ∘ x̂)), per column.
  dxhat = dy.array().colwise() * gamma_.array().col(0);
  auto mean_d = stats_.block(0, 0, 1, cols_);
  auto mean_dx = stats_.block(1, 0, 1, cols_);
  mean_d.noalias() = dxhat.colwise().sum() * inv_n;
  mean_dx = (dxhat.array() * xhat.array()).colwise().sum().matrix() * inv_n;
  dxhat.array() -= xhat.array().rowwise() * mean_dx.array().row(0);
  dxhat.rowwise() -= mean_d.row(0);
  dx = dxhat.array().rowwise() * inv_std.array().row(0);
}

template class LayerNorm<float>;
template class LayerNorm<double>;

}  // namespace perch::policy
