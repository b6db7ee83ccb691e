#pragma once
// Adam (Kingma & Ba 2015) with bias correction, optional decoupled weight decay (AdamW,
// Loshchilov & Hutter 2019) and optional clipping of the global gradient norm, on a flat
// parameter vector.

#include <cstdint>

#include "policy/matrix.h"

namespace perch::policy {

struct AdamConfig {
  double learning_rate = 1e-3;  ///< α (thesis Table A.1: 1e-3 for actor and critic), > 0
  double beta1 = 0.9;           ///< first-moment decay, [0, 1) (Kingma & Ba)
  double beta2 = 0.999;         ///< second-moment decay, [0, 1) (Kingma & Ba)
  double epsilon = 1e-8;        ///< denominator guard, > 0 (Kingma & Ba)
  double weight_decay = 0.0;    ///< decoupled decay per step, θ −= α·wd·θ; ≥ 0, 0 = off
  double max_grad_norm = 0.0;   ///< clip ‖g‖₂ to this before the step; ≥ 0, 0 = off
};

/// Throws std::invalid_argument naming the bad field and value.
void validate(const AdamConfig& config);

template <class S>
class Adam {
 public:
  Adam(const AdamConfig& config, Eigen::Index size);

  /// One step: θ −= α · m̂ / (sqrt(v̂) + ε) (− α·wd·θ). The gradient is taken as given
  /// (scaled in place if clipping applies). Returns the gradient norm before clipping.
  S step(Eigen::Ref<Vec<S>> params, Vec<S>& grads);

  std::int64_t steps() const { return t_; }
  /// Changes α from the next step on (a learning-rate schedule); > 0, throws otherwise.
  void set_learning_rate(double learning_rate);
  double learning_rate() const { return config_.learning_rate; }
  const Vec<S>& first_moment() const { return m_; }
  const Vec<S>& second_moment() const { return v_; }

 private:
  AdamConfig config_;
  Vec<S> m_, v_;
  std::int64_t t_ = 0;
};

}  // namespace perch::policy
