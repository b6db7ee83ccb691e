#pragma once
// The actor and critic networks of Fig. B.1, as one layer stack:
//
//   trunk:  x_t → Dense → [LayerNorm] → ReLU → (LSTM over the window | Dense → [LN] → ReLU) → z
//   head:   [z; late] → Dense → [LayerNorm] → ReLU → Dense → (tanh | linear) → y
//
// or, with late_at_input (MLP only), x = [x_t; late] and the head takes z alone. With layers = 2
// (MLP only) the trunk's second layer is left out (z is the first layer's output): the two-layer
// MLPs of TD3's and SB3's reference code (net_arch [400, 300] with last_hidden). The last hidden
// layer, the head's input, is last_hidden wide; every other hidden layer is `hidden` wide.
//
// x_t are the per-step inputs of a time-major window of T steps (T = 1 for the MLP); z is the
// second layer's output at the window's last step; `late` is concatenated after the trunk (the
// critic's action a_t, which exists only at the last step). Because the action enters after the
// trunk, one trunk pass serves Q(s, π(s)) and Q(s, a_demo), and dQ/da needs only the head. With
// late_at_input every forward_head is a whole pass, and dQ/da goes through every layer.
//
// All parameters live in one flat vector (see parameter_layout.h); all workspaces are allocated
// in the constructor for at most max_batch samples, so forward and backward never allocate.

#include <cstdint>
#include <memory>
#include <random>
#include <vector>

#include "policy/dense.h"
#include "policy/layer_norm.h"
#include "policy/lstm.h"
#include "policy/matrix.h"
#include "policy/parameter_layout.h"

namespace perch::policy {

enum class Head : std::uint32_t { kLinear = 0, kTanh = 1 };

/// Shape of a network. Validated by the Network constructor and by weight-file loading.
struct NetworkSpec {
  int step_input_dim = 0;   ///< features fed at every step of the window, ≥ 1
  int goal_dim = 0;         ///< leading rows of the per-step input that are the goal g, in [0, step_input_dim]
  int late_input_dim = 0;   ///< features joined to the trunk output (critic: act_dim), ≥ 0
  int hidden = 128;         ///< width of the hidden layers before the last (Fig. B.1: 128), ≥ 1
  int last_hidden = 0;      ///< width of the last hidden layer (the head's input), ≥ 1; 0: `hidden`
  int layers = 3;           ///< hidden layers: 3 (Fig. B.1), or 2 (non-recurrent: no second layer)
  int output_dim = 1;       ///< head size (actor: act_dim; critic: 1), ≥ 1
  int window = 1;           ///< T, steps per window (thesis Table A.1: 8); 1 for the MLP
  bool recurrent = false;   ///< second layer is an LSTM (Fig. B.1) instead of Dense+ReLU
  bool layer_norm = false;  ///< LayerNorm before each hidden ReLU (actor, for parameter noise)
  Head head = Head::kLinear;
  /// The late input joins layer 1's input, [x; late], instead of the trunk's output (the critic
  /// Q([s, a]) of TD3 and Stable-Baselines3). Non-recurrent only. A trunk pass then serves one
  /// late input: forward_head runs the whole network.
  bool late_at_input = false;

  bool operator==(const NetworkSpec&) const = default;
};

/// Throws std::invalid_argument naming the bad field and value.
void validate(const NetworkSpec& spec);
/// The last hidden layer's width: last_hidden, or hidden where it is 0.
inline int last_hidden_width(const NetworkSpec& spec) { return spec.last_hidden > 0 ? spec.last_hidden : spec.hidden; }
/// Hidden layer widths, input to output (the PolicyWeights_ message's `hidden`).
std::vector<int> hidden_widths(const NetworkSpec& spec);

template <class S>
class Network {
 public:
  Network(const NetworkSpec& spec, int max_batch);
  Network(const Network&) = delete;
  Network& operator=(const Network&) = delete;

  const NetworkSpec& spec() const { return spec_; }
  int max_batch() const { return max_batch_; }
  const ParameterLayout& layout() const { return layout_; }
  /// The flat parameter vector and its gradient (same layout).
  const Vec<S>& params() const { return params_; }
  /// The parameters in place (optimizers, Polyak, parameter noise): a fixed-size view, so nothing
  /// can hand the network a new buffer while its layers view the old one.
  Eigen::Map<Vec<S>> mutable_params() { return Eigen::Map<Vec<S>>(params_.data(), params_.size()); }
  /// Copies `p` into the parameters. Throws std::invalid_argument if its size is not the layout's.
  void set_params(const Eigen::Ref<const Vec<S>>& p);
  Vec<S>& grads() { return grads_; }
  const Vec<S>& grads() const { return grads_; }

  /// Seeded initialization (see Dense::init, Lstm::init; the head's weights are ±3e-3, DDPG).
  void init(std::mt19937_64& rng);
  void zero_grads() { grads_.setZero(); }
  /// Copies the parameters of a network of the same spec (targets, perturbed actors).
  void copy_params_from(const Network& other);

  /// Trunk on x (step_input_dim × window·batch, time-major); keeps its activations. With
  /// late_at_input it only stores x: the trunk runs in forward_head.
  void forward_trunk(CRef<S> x, int batch);
  /// Head on the last trunk output and late (late_input_dim × batch); y: output_dim × batch.
  /// With late_at_input: the whole network on the stored x and late.
  void forward_head(CRef<S> late, MRef<S> y);
  /// forward_trunk then forward_head.
  void forward(CRef<S> x, CRef<S> late, int batch, MRef<S> y);

  /// Backward from dL/dy through the whole network for the last forward; accumulates into grads().
  void backward(CRef<S> dy);
  /// dL/d(late) only, through the head (and the trunk with late_at_input), with no parameter
  /// gradients: the critic's dQ/da.
  void backward_late_input(CRef<S> dy, MRef<S> d_late);

  /// Matrix-product FLOPs done since construction (forward and backward), for benchmarks.
  std::uint64_t flops() const { return flops_; }

 private:
  void hidden_forward(Dense<S>& dense, LayerNorm<S>* ln, CRef<S> x, MRef<S> pre, MRef<S> act);
  // Backward of Dense → [LN] → ReLU: d_act is overwritten; returns the pre-activation gradient.
  MRef<S> hidden_backward(Dense<S>& dense, LayerNorm<S>* ln, CRef<S> x, CRef<S> act, MRef<S> d_act, MRef<S> d_pre,
                          bool param_grads);
  // Layers 1 and 2 on x_ (batch_ samples); z into joined_'s top rows.
  void run_trunk();
  // Head and third layer backward; leaves dL/d[z; late] in d_joined_.
  void head_backward(CRef<S> dy, bool param_grads);
  // Layers 2 and 1 backward from d_joined_'s top rows; returns layer 1's pre-activation gradient.
  MRef<S> trunk_backward(bool param_grads);

  NetworkSpec spec_;
  int max_batch_;
  int batch_ = 0;
  ParameterLayout layout_;
  Vec<S> params_, grads_;

  Dense<S> l1_, l3_, head_;
  std::unique_ptr<Dense<S>> l2_dense_;
  std::unique_ptr<Lstm<S>> l2_lstm_;
  std::unique_ptr<LayerNorm<S>> ln1_, ln2_, ln3_;

  // Activations (columns: window·batch for the first two layers, batch after the trunk).
  Mat<S> x_;          // (step_input [+ late]) × T·B: copy of the trunk input
  Mat<S> d_x_;        // its gradient, late_at_input only
  Mat<S> pre1_, a1_;  // hidden × T·B
  Mat<S> pre2_, a2_;  // hidden × T·B (LSTM: a2_ holds h_t of every step); empty with layers = 2
  Mat<S> joined_;     // (hidden + late) × B: [z; late]
  Mat<S> pre3_, a3_;  // last hidden × B
  Mat<S> y_;          // output × B
  // Gradients of the activations.
  Mat<S> d_y_, d_a3_, d_pre3_, d_joined_, d_a2_, d_pre2_, d_a1_, d_pre1_;

  std::uint64_t flops_ = 0;
};

}  // namespace perch::policy
