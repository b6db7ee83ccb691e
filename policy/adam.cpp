#include "policy/adam.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace perch::policy {

void validate(const AdamConfig& c) {
  auto fail = [](const std::string& what, double v) {
    throw std::invalid_argument("adam: " + what + ", got " + std::to_string(v));
  };
  if (!(c.learning_rate > 0)) fail("learning_rate must be > 0", c.learning_rate);
  if (!(c.beta1 >= 0 && c.beta1 < 1)) fail("beta1 must be in [0, 1)", c.beta1);
  if (!(c.beta2 >= 0 && c.beta2 < 1)) fail("beta2 must be in [0, 1)", c.beta2);
  if (!(c.epsilon > 0)) fail("epsilon must be > 0", c.epsilon);
  if (!(c.weight_decay >= 0)) fail("weight_decay must be >= 0", c.weight_decay);
  if (!(c.max_grad_norm >= 0)) fail("max_grad_norm must be >= 0", c.max_grad_norm);
}

template <class S>
Adam<S>::Adam(const AdamConfig& config, Eigen::Index size)
    : config_((validate(config), config)), m_(Vec<S>::Zero(size)), v_(Vec<S>::Zero(size)) {}

template <class S>
S Adam<S>::step(Eigen::Ref<Vec<S>> params, Vec<S>& grads) {
  if (params.size() != m_.size() || grads.size() != m_.size())
    throw std::invalid_argument("adam: vector of size " + std::to_string(params.size()) + " for an optimizer of size " +
                                std::to_string(m_.size()));
  const S norm = grads.norm();
  // Global gradient-norm clip.
  if (config_.max_grad_norm > 0 && norm > static_cast<S>(config_.max_grad_norm)) {
    grads *= static_cast<S>(config_.max_grad_norm) / norm;
  }
  ++t_;
  const S b1 = static_cast<S>(config_.beta1);
  const S b2 = static_cast<S>(config_.beta2);
  // Moments, then the bias-corrected step α·m̂/(sqrt(v̂)+ε) folded into one scale per vector.
  m_ = b1 * m_ + (S(1) - b1) * grads;
  v_ = b2 * v_ + (S(1) - b2) * grads.cwiseProduct(grads);
  const double c1 = 1.0 - std::pow(config_.beta1, static_cast<double>(t_));
  const double c2 = 1.0 - std::pow(config_.beta2, static_cast<double>(t_));
  const S lr = static_cast<S>(config_.learning_rate);
  if (config_.weight_decay > 0) params *= S(1) - lr * static_cast<S>(config_.weight_decay);
  const S step = static_cast<S>(config_.learning_rate / c1);
  const S eps_hat = static_cast<S>(config_.epsilon);
  const S inv_sqrt_c2 = static_cast<S>(1.0 / std::sqrt(c2));
  params.array() -= step * m_.array() / ((v_.array().sqrt() * inv_sqrt_c2) + eps_hat);
  return norm;
}

template <class S>
void Adam<S>::set_learning_rate(double learning_rate) {
  AdamConfig c = config_;
  c.learning_rate = learning_rate;
  validate(c);
  config_ = c;
}

template class Adam<float>;
template class Adam<double>;

}  // namespace perch::policy
