#include "policy/dense.h"

#include <cmath>

namespace perch::policy {

template <class S>
Dense<S>::Dense(int in_dim, int out_dim) : in_dim_(in_dim), out_dim_(out_dim) {}

template <class S>
void Dense<S>::declare(ParameterLayout& layout) {
  w_slot_ = layout.reserve(out_dim_, in_dim_, true);
  b_slot_ = layout.reserve(out_dim_, 1, true);
}

template <class S>
void Dense<S>::bind(S* values, S* grads) {
  bind_map(W_, values, w_slot_);
  bind_map(b_, values, b_slot_);
  bind_map(dW_, grads, w_slot_);
  bind_map(db_, grads, b_slot_);
}

template <class S>
void Dense<S>::init(std::mt19937_64& rng, S scale) {
  const double r = static_cast<double>(scale) / std::sqrt(static_cast<double>(in_dim_));
  std::uniform_real_distribution<double> u(-r, r);
  for (Eigen::Index i = 0; i < W_.size(); ++i) W_.data()[i] = static_cast<S>(u(rng));
  for (Eigen::Index i = 0; i < b_.size(); ++i) b_.data()[i] = static_cast<S>(u(rng));
}

template <class S>
void Dense<S>::forward(CRef<S> x, MRef<S> y) const {
  // Bias broadcast first, then accumulate W x: Eigen's `y = W x` would zero y before the product.
  y.colwise() = b_.col(0);
  y.noalias() += W_ * x;
}

template <class S>
void Dense<S>::accumulate_grads(CRef<S> x, CRef<S> dy) {
  dW_.noalias() += dy * x.transpose();
  db_.col(0) += dy.rowwise().sum();
}

template <class S>
void Dense<S>::backward_input(CRef<S> dy, MRef<S> dx) const {
  dx.noalias() = W_.transpose() * dy;
}

template class Dense<float>;
template class Dense<double>;

}  // namespace perch::policy
