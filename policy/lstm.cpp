#include "policy/lstm.h"

#include <cmath>

namespace perch::policy {

template <class S>
Lstm<S>::Lstm(int in_dim, int hidden, int max_steps, int max_batch)
    : in_dim_(in_dim),
      hidden_(hidden),
      xh_(in_dim + hidden, max_steps * max_batch),
      dxh_(in_dim + hidden, max_batch),
      gates_(4 * hidden, max_steps * max_batch),
      cell_(hidden, max_steps * max_batch),
      tanh_c_(hidden, max_steps * max_batch),
      dz_(4 * hidden, max_steps * max_batch),
      dh_next_(hidden, max_batch),
      dc_next_(hidden, max_batch) {}

template <class S>
void Lstm<S>::declare(ParameterLayout& layout) {
  w_slot_ = layout.reserve(4 * hidden_, in_dim_ + hidden_, true);
  b_slot_ = layout.reserve(4 * hidden_, 1, true);
}

template <class S>
void Lstm<S>::bind(S* values, S* grads) {
  bind_map(W_, values, w_slot_);
  bind_map(b_, values, b_slot_);
  bind_map(dW_, grads, w_slot_);
  bind_map(db_, grads, b_slot_);
}

template <class S>
void Lstm<S>::init(std::mt19937_64& rng) {
  const double r = 1.0 / std::sqrt(static_cast<double>(hidden_));
  std::uniform_real_distribution<double> u(-r, r);
  for (Eigen::Index i = 0; i < W_.size(); ++i) W_.data()[i] = static_cast<S>(u(rng));
  // Forget-gate bias 1 (Jozefowicz et al. 2015): remember by default.
  b_.setZero();
  b_.middleRows(hidden_, hidden_).setOnes();
}

template <class S>
void Lstm<S>::forward(CRef<S> x, int steps, int batch, MRef<S> h) {
  steps_ = steps;
  batch_ = batch;
  const int H = hidden_;
  const Eigen::Index n = static_cast<Eigen::Index>(steps) * batch;
  // [x_t; h_{t−1}] for every step; the h rows are filled as the sweep goes.
  xh_.topRows(in_dim_).leftCols(n) = x;
  for (int t = 0; t < steps; ++t) {
    auto zt = gates_.middleCols(t * batch, batch);
    auto ct = cell_.middleCols(t * batch, batch);
    auto tct = tanh_c_.middleCols(t * batch, batch);
    auto ht = h.middleCols(t * batch, batch);
    // z_t = b + Wx x_t + Wh h_{t−1} (bias first: `z = W·xh` would zero z before the product);
    // the first step starts from h = 0, so only Wx is needed there.
    zt.colwise() = b_.col(0);
    if (t > 0) {
      zt.noalias() += W_ * xh_.middleCols(t * batch, batch);
    } else {
      zt.noalias() += W_.leftCols(in_dim_) * xh_.topRows(in_dim_).leftCols(batch);
    }
    // Gates: i, f, o sigmoid; g tanh.
    auto zif = zt.topRows(2 * H).array();
    zif = S(1) / (S(1) + (-zif).exp());
    auto zg = zt.middleRows(2 * H, H).array();
    zg = zg.tanh();
    auto zo = zt.bottomRows(H).array();
    zo = S(1) / (S(1) + (-zo).exp());
    // c_t = f ∘ c_{t−1} + i ∘ g;  h_t = o ∘ tanh(c_t).
    if (t > 0) {
      ct = zt.middleRows(H, H).cwiseProduct(cell_.middleCols((t - 1) * batch, batch)) +
           zt.topRows(H).cwiseProduct(zt.middleRows(2 * H, H));
    } else {
      ct = zt.topRows(H).cwiseProduct(zt.middleRows(2 * H, H));
    }
    tct = ct.array().tanh();
    ht = zt.bottomRows(H).cwiseProduct(tct);
    if (t + 1 < steps) xh_.bottomRows(H).middleCols((t + 1) * batch, batch) = ht;
  }
}

template <class S>
void Lstm<S>::backward(CRef<S> dh, MRef<S> dx) {
  const int H = hidden_;
  const int B = batch_;
  const Eigen::Index n = static_cast<Eigen::Index>(steps_) * B;
  const bool last_only = dh.cols() == B && steps_ > 1;
  auto dhn = dh_next_.leftCols(B);
  auto dcn = dc_next_.leftCols(B);
  auto dxh = dxh_.leftCols(B);
  dhn.setZero();
  dcn.setZero();
  // Backward sweep through time, t = T−1 … 0.
  for (int t = steps_ - 1; t >= 0; --t) {
    const auto zt = gates_.middleCols(t * B, B);
    const auto i = zt.topRows(H).array();
    const auto f = zt.middleRows(H, H).array();
    const auto g = zt.middleRows(2 * H, H).array();
    const auto o = zt.bottomRows(H).array();
    const auto tc = tanh_c_.middleCols(t * B, B).array();
    auto dzt = dz_.middleCols(t * B, B);
    // dh_t = dL/dh_t + the recurrent gradient from step t+1 (kept in dhn).
    if (!last_only) {
      dhn += dh.middleCols(t * B, B);
    } else if (t == steps_ - 1) {
      dhn = dh;
    }
    // do, then dc_t = dh ∘ o ∘ (1 − tanh²c) + dc_{t+1} ∘ f_{t+1} (already in dcn).
    dzt.bottomRows(H).array() = dhn.array() * tc * o * (S(1) - o);
    dcn.array() += dhn.array() * o * (S(1) - tc.square());
    // di, dg, df through the gate nonlinearities.
    dzt.topRows(H).array() = dcn.array() * g * i * (S(1) - i);
    dzt.middleRows(2 * H, H).array() = dcn.array() * i * (S(1) - g.square());
    if (t > 0) {
      dzt.middleRows(H, H).array() = dcn.array() * cell_.middleCols((t - 1) * B, B).array() * f * (S(1) - f);
      dcn.array() *= f;
      // [dx_t; dh_{t−1}] = Wᵀ dz_t in one product.
      dxh.noalias() = W_.transpose() * dzt;
      dx.middleCols(t * B, B) = dxh.topRows(in_dim_);
      dhn = dxh.bottomRows(H);
    } else {
      dzt.middleRows(H, H).setZero();
      dx.leftCols(B).noalias() = W_.leftCols(in_dim_).transpose() * dzt;
    }
  }
  // Weight gradient over all steps at once: dW += dz · [x; h_prev]ᵀ (the h_{−1} block is zero).
  xh_.bottomRows(H).leftCols(B).setZero();
  auto dz = dz_.leftCols(n);
  dW_.noalias() += dz * xh_.leftCols(n).transpose();
  db_.col(0) += dz.rowwise().sum();
}

template <class S>
std::uint64_t Lstm<S>::forward_flops(int steps, int batch) const {
  return gemm_flops(4 * hidden_, in_dim_, batch) +
         gemm_flops(4 * hidden_, in_dim_ + hidden_, static_cast<std::int64_t>(steps - 1) * batch);
}

template <class S>
std::uint64_t Lstm<S>::backward_flops(int steps, int batch) const {
  const std::int64_t n = static_cast<std::int64_t>(steps) * batch;
  return gemm_flops(in_dim_, 4 * hidden_, batch) +
         gemm_flops(in_dim_ + hidden_, 4 * hidden_, static_cast<std::int64_t>(steps - 1) * batch) +
         gemm_flops(4 * hidden_, n, in_dim_ + hidden_);
}

template class Lstm<float>;
template class Lstm<double>;

}  // namespace perch::policy
