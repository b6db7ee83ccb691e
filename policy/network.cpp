#include "policy/network.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "policy/relu.h"
#include "policy/tanh.h"

namespace perch::policy {

void validate(const NetworkSpec& spec) {
  auto fail = [](const std::string& what) { throw std::invalid_argument("network spec: " + what); };
  if (spec.step_input_dim < 1) fail("step_input_dim must be >= 1, got " + std::to_string(spec.step_input_dim));
  if (spec.goal_dim < 0 || spec.goal_dim > spec.step_input_dim)
    fail("goal_dim must be in [0, step_input_dim = " + std::to_string(spec.step_input_dim) + "], got " +
         std::to_string(spec.goal_dim));
  if (spec.late_input_dim < 0) fail("late_input_dim must be >= 0, got " + std::to_string(spec.late_input_dim));
  if (spec.hidden < 1) fail("hidden must be >= 1, got " + std::to_string(spec.hidden));
  if (spec.last_hidden < 0) fail("last_hidden must be >= 0 (0: hidden), got " + std::to_string(spec.last_hidden));
  if (spec.layers != 2 && spec.layers != 3) fail("layers must be 2 or 3, got " + std::to_string(spec.layers));
  if (spec.layers == 2 && spec.recurrent)
    fail("layers 2 is for non-recurrent networks (the LSTM is the second layer, Fig. B.1)");
  if (spec.output_dim < 1) fail("output_dim must be >= 1, got " + std::to_string(spec.output_dim));
  if (spec.window < 1) fail("window must be >= 1, got " + std::to_string(spec.window));
  if (!spec.recurrent && spec.window != 1)
    fail("window must be 1 for a non-recurrent network, got " + std::to_string(spec.window));
  if (spec.late_at_input && spec.late_input_dim < 1)
    fail("late_at_input needs a late input (late_input_dim >= 1), got late_input_dim " +
         std::to_string(spec.late_input_dim));
  if (spec.late_at_input && spec.recurrent)
    fail("late_at_input is for non-recurrent networks (the LSTM critic takes a_t after its trunk, Fig. B.1)");
  if (spec.head != Head::kLinear && spec.head != Head::kTanh)
    fail("head must be 0 (linear) or 1 (tanh), got " + std::to_string(static_cast<std::uint32_t>(spec.head)));
}

std::vector<int> hidden_widths(const NetworkSpec& spec) {
  std::vector<int> w(static_cast<std::size_t>(spec.layers), spec.hidden);
  w.back() = last_hidden_width(spec);
  return w;
}

namespace {
int checked_batch(int max_batch) {
  if (max_batch < 1) throw std::invalid_argument("network: max_batch must be >= 1, got " + std::to_string(max_batch));
  return max_batch;
}
}  // namespace

template <class S>
Network<S>::Network(const NetworkSpec& spec, int max_batch)
    : spec_((validate(spec), spec)),
      max_batch_(checked_batch(max_batch)),
      l1_(spec.step_input_dim + (spec.late_at_input ? spec.late_input_dim : 0), spec.hidden),
      l3_(spec.hidden + (spec.late_at_input ? 0 : spec.late_input_dim), last_hidden_width(spec)),
      head_(last_hidden_width(spec), spec.output_dim) {
  const int H = spec.hidden;
  const int H3 = last_hidden_width(spec);
  const int T = spec.window;
  const int B = max_batch;
  // Layers, in the order their tensors appear in the flat vector (and in weight files).
  l1_.declare(layout_);
  if (spec.layer_norm) ln1_ = std::make_unique<LayerNorm<S>>(H, T * B);
  if (ln1_) ln1_->declare(layout_);
  if (spec.recurrent) {
    l2_lstm_ = std::make_unique<Lstm<S>>(H, H, T, B);
    l2_lstm_->declare(layout_);
  } else if (spec.layers == 3) {
    l2_dense_ = std::make_unique<Dense<S>>(H, H);
    l2_dense_->declare(layout_);
    if (spec.layer_norm) ln2_ = std::make_unique<LayerNorm<S>>(H, B);
    if (ln2_) ln2_->declare(layout_);
  }
  l3_.declare(layout_);
  if (spec.layer_norm) ln3_ = std::make_unique<LayerNorm<S>>(H3, B);
  if (ln3_) ln3_->declare(layout_);
  head_.declare(layout_);

  params_ = Vec<S>::Zero(layout_.size());
  grads_ = Vec<S>::Zero(layout_.size());
  S* p = params_.data();
  S* g = grads_.data();
  l1_.bind(p, g);
  if (ln1_) ln1_->bind(p, g);
  if (l2_lstm_) l2_lstm_->bind(p, g);
  if (l2_dense_) l2_dense_->bind(p, g);
  if (ln2_) ln2_->bind(p, g);
  l3_.bind(p, g);
  if (ln3_) ln3_->bind(p, g);
  head_.bind(p, g);

  // Workspaces for max_batch samples.
  const int TB = T * B;
  const int L_in = spec.late_at_input ? spec.late_input_dim : 0;  // late rows of layer 1's input
  const int L = spec.late_at_input ? 0 : spec.late_input_dim;     // late rows of layer 3's input
  x_.resize(spec.step_input_dim + L_in, TB);
  d_x_.resize(spec.step_input_dim + L_in, L_in > 0 ? B : 0);
  pre1_.resize(H, spec.layer_norm ? TB : 0);
  a1_.resize(H, TB);
  pre2_.resize(H, ln2_ ? B : 0);
  a2_.resize(H, spec.recurrent ? TB : (l2_dense_ ? B : 0));
  joined_.resize(H + L, B);
  pre3_.resize(H3, spec.layer_norm ? B : 0);
  a3_.resize(H3, B);
  y_.resize(spec.output_dim, B);
  d_y_.resize(spec.output_dim, B);
  d_a3_.resize(H3, B);
  d_pre3_.resize(H3, spec.layer_norm ? B : 0);
  d_joined_.resize(H + L, B);
  d_a2_.resize(H, l2_dense_ ? B : 0);
  d_pre2_.resize(H, ln2_ ? B : 0);
  d_a1_.resize(H, TB);
  d_pre1_.resize(H, spec.layer_norm ? TB : 0);
}

template <class S>
void Network<S>::init(std::mt19937_64& rng) {
  params_.setZero();
  l1_.init(rng, S(1));
  if (ln1_) ln1_->init();
  if (l2_lstm_) l2_lstm_->init(rng);
  if (l2_dense_) l2_dense_->init(rng, S(1));
  if (ln2_) ln2_->init();
  l3_.init(rng, S(1));
  if (ln3_) ln3_->init();
  // Small head so initial actions and values start near zero (DDPG, Lillicrap et al.: ±3e-3).
  head_.init(rng, static_cast<S>(3e-3 * std::sqrt(static_cast<double>(last_hidden_width(spec_)))));
}

template <class S>
void Network<S>::set_params(const Eigen::Ref<const Vec<S>>& p) {
  if (p.size() != params_.size()) {
    throw std::invalid_argument("network: " + std::to_string(p.size()) + " parameters for a layout of " +
                                std::to_string(params_.size()));
  }
  params_ = p;  // into the existing buffer, which the layers view
}

template <class S>
void Network<S>::copy_params_from(const Network& other) {
  if (!(other.spec_ == spec_)) throw std::invalid_argument("network: copy between different specs");
  params_ = other.params_;
}

template <class S>
void Network<S>::hidden_forward(Dense<S>& dense, LayerNorm<S>* ln, CRef<S> x, MRef<S> pre, MRef<S> act) {
  if (ln) {
    dense.forward(x, pre);
    ln->forward(pre, act);
  } else {
    dense.forward(x, act);
  }
  Relu<S>::forward(act, act);
  flops_ += gemm_flops(dense.out_dim(), dense.in_dim(), x.cols());
}

template <class S>
MRef<S> Network<S>::hidden_backward(Dense<S>& dense, LayerNorm<S>* ln, CRef<S> x, CRef<S> act, MRef<S> d_act,
                                    MRef<S> d_pre, bool param_grads) {
  Relu<S>::backward(act, d_act, d_act);
  if (ln) {
    ln->backward(d_act, d_pre, param_grads);
  }
  MRef<S> g = ln ? d_pre : d_act;
  if (param_grads) {
    dense.accumulate_grads(x, g);
    flops_ += gemm_flops(dense.out_dim(), x.cols(), dense.in_dim());
  }
  return g;
}

template <class S>
void Network<S>::forward_trunk(CRef<S> x_in, int batch) {
  if (batch < 1 || batch > max_batch_ || x_in.cols() != static_cast<Eigen::Index>(spec_.window) * batch ||
      x_in.rows() != spec_.step_input_dim)
    throw std::invalid_argument("network: trunk input " + std::to_string(x_in.rows()) + "x" +
                                std::to_string(x_in.cols()) + " does not fit batch " + std::to_string(batch));
  batch_ = batch;
  const Eigen::Index n = static_cast<Eigen::Index>(spec_.window) * batch;
  x_.topRows(spec_.step_input_dim).leftCols(n) = x_in;
  // With the late input at layer 1, the trunk runs in forward_head, once the late input is known.
  if (!spec_.late_at_input) run_trunk();
}

template <class S>
void Network<S>::run_trunk() {
  const int H = spec_.hidden;
  const int batch = batch_;
  const Eigen::Index n = static_cast<Eigen::Index>(spec_.window) * batch;
  auto x = x_.leftCols(n);
  // Layer 1 on every step of the window at once.
  hidden_forward(l1_, ln1_.get(), x, pre1_.leftCols(ln1_ ? n : 0), a1_.leftCols(n));
  // Layer 2: LSTM over the window, or Dense → [LN] → ReLU; z = output at the last step.
  if (l2_lstm_) {
    l2_lstm_->forward(a1_.leftCols(n), spec_.window, batch, a2_.leftCols(n));
    flops_ += l2_lstm_->forward_flops(spec_.window, batch);
    joined_.topRows(H).leftCols(batch) = a2_.middleCols(n - batch, batch);
  } else if (l2_dense_) {
    hidden_forward(*l2_dense_, ln2_.get(), a1_.leftCols(batch), pre2_.leftCols(ln2_ ? batch : 0), a2_.leftCols(batch));
    joined_.topRows(H).leftCols(batch) = a2_.leftCols(batch);
  } else {
    joined_.topRows(H).leftCols(batch) = a1_.leftCols(batch);  // layers = 2: z is layer 1's output
  }
}

template <class S>
void Network<S>::forward_head(CRef<S> late, MRef<S> y) {
  const int B = batch_;
  if (late.rows() != spec_.late_input_dim || late.cols() != B || y.rows() != spec_.output_dim || y.cols() != B)
    throw std::invalid_argument("network: head input " + std::to_string(late.rows()) + "x" +
                                std::to_string(late.cols()) + " or output does not fit batch " + std::to_string(B));
  if (spec_.late_at_input) {
    // [x; late] → trunk → z (non-recurrent: the window is one step).
    x_.bottomRows(spec_.late_input_dim).leftCols(B) = late;
    run_trunk();
  } else if (spec_.late_input_dim > 0) {
    joined_.bottomRows(spec_.late_input_dim).leftCols(B) = late;  // [z; late]
  }
  // → Dense → [LN] → ReLU → Dense → (tanh | linear).
  hidden_forward(l3_, ln3_.get(), joined_.leftCols(B), pre3_.leftCols(ln3_ ? B : 0), a3_.leftCols(B));
  auto yy = y_.leftCols(B);
  head_.forward(a3_.leftCols(B), yy);
  flops_ += gemm_flops(head_.out_dim(), head_.in_dim(), B);
  if (spec_.head == Head::kTanh) Tanh<S>::forward(yy, yy);
  y = yy;
}

template <class S>
void Network<S>::forward(CRef<S> x, CRef<S> late, int batch, MRef<S> y) {
  forward_trunk(x, batch);
  forward_head(late, y);
}

template <class S>
void Network<S>::head_backward(CRef<S> dy, bool param_grads) {
  const int H3 = head_.in_dim();
  const int B = batch_;
  auto d_y = d_y_.leftCols(B);
  d_y = dy;
  if (spec_.head == Head::kTanh) Tanh<S>::backward(y_.leftCols(B), d_y, d_y);
  if (param_grads) {
    head_.accumulate_grads(a3_.leftCols(B), d_y);
    flops_ += gemm_flops(head_.out_dim(), B, H3);
  }
  head_.backward_input(d_y, d_a3_.leftCols(B));
  flops_ += gemm_flops(H3, head_.out_dim(), B);
  MRef<S> g = hidden_backward(l3_, ln3_.get(), joined_.leftCols(B), a3_.leftCols(B), d_a3_.leftCols(B),
                              d_pre3_.leftCols(ln3_ ? B : 0), param_grads);
  l3_.backward_input(g, d_joined_.leftCols(B));
  flops_ += gemm_flops(l3_.in_dim(), H3, B);
}

template <class S>
MRef<S> Network<S>::trunk_backward(bool param_grads) {
  const int H = spec_.hidden;
  const int B = batch_;
  const Eigen::Index n = static_cast<Eigen::Index>(spec_.window) * B;
  // Layer 2: the gradient reaches only the last step's output z.
  if (l2_lstm_) {
    l2_lstm_->backward(d_joined_.topRows(H).leftCols(B), d_a1_.leftCols(n));
    flops_ += l2_lstm_->backward_flops(spec_.window, B);
  } else if (l2_dense_) {
    auto d_a2 = d_a2_.leftCols(B);
    d_a2 = d_joined_.topRows(H).leftCols(B);
    MRef<S> g = hidden_backward(*l2_dense_, ln2_.get(), a1_.leftCols(B), a2_.leftCols(B), d_a2,
                                d_pre2_.leftCols(ln2_ ? B : 0), param_grads);
    l2_dense_->backward_input(g, d_a1_.leftCols(B));
    flops_ += gemm_flops(H, H, B);
  } else {
    d_a1_.leftCols(B) = d_joined_.topRows(H).leftCols(B);  // layers = 2: z is layer 1's output
  }
  // Layer 1, up to its pre-activation gradient.
  return hidden_backward(l1_, ln1_.get(), x_.leftCols(n), a1_.leftCols(n), d_a1_.leftCols(n),
                         d_pre1_.leftCols(ln1_ ? n : 0), param_grads);
}

template <class S>
void Network<S>::backward(CRef<S> dy) {
  head_backward(dy, true);
  trunk_backward(true);  // layer 1's input gradient is not needed
}

template <class S>
void Network<S>::backward_late_input(CRef<S> dy, MRef<S> d_late) {
  head_backward(dy, false);
  if (!spec_.late_at_input) {
    d_late = d_joined_.bottomRows(spec_.late_input_dim).leftCols(batch_);
    return;
  }
  // Through the trunk to layer 1's input, whose last rows are the late input.
  MRef<S> g = trunk_backward(false);
  auto d_x = d_x_.leftCols(batch_);
  l1_.backward_input(g, d_x);
  flops_ += gemm_flops(l1_.in_dim(), spec_.hidden, batch_);
  d_late = d_x.bottomRows(spec_.late_input_dim);
}

template class Network<float>;
template class Network<double>;

}  // namespace perch::policy
