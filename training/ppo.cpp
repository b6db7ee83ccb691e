#include "training/ppo.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numeric>
#include <stdexcept>
#include <string>

#include "policy/weight_file.h"

namespace perch::training {

namespace {
constexpr double kLog2Pi = 1.8378770664093453;  // log 2π
}  // namespace

void validate(const PpoConfig& c) {
  auto fail = [](const std::string& what, double v) {
    throw std::invalid_argument("ppo config: " + what + ", got " + std::to_string(v));
  };
  if (c.envs < 1) fail("envs must be >= 1", c.envs);
  if (c.steps_per_env < 1) fail("steps_per_env must be >= 1", c.steps_per_env);
  if (c.minibatch < 1) fail("minibatch must be >= 1", c.minibatch);
  if (c.epochs < 1) fail("epochs must be >= 1", c.epochs);
  if (!(c.gamma >= 0 && c.gamma <= 1)) fail("gamma must be in [0, 1]", c.gamma);
  if (!(c.gae_lambda >= 0 && c.gae_lambda <= 1)) fail("gae_lambda must be in [0, 1]", c.gae_lambda);
  if (!(c.clip > 0)) fail("clip must be > 0", c.clip);
  if (!(c.entropy_coef >= 0)) fail("entropy_coef must be >= 0", c.entropy_coef);
  if (!(c.value_coef >= 0)) fail("value_coef must be >= 0", c.value_coef);
  if (!(c.learning_rate > 0)) fail("learning_rate must be > 0", c.learning_rate);
  if (!(c.max_grad_norm >= 0)) fail("max_grad_norm must be >= 0", c.max_grad_norm);
  if (!std::isfinite(c.log_std_init)) fail("log_std_init must be finite", c.log_std_init);
  if (c.env_steps < 1) fail("env_steps must be >= 1", static_cast<double>(c.env_steps));
  if (c.eval_every_env_steps < 1)
    fail("eval_every_env_steps must be >= 1", static_cast<double>(c.eval_every_env_steps));
}

void PpoRollout::resize(int input_dim, int act_dim, int n_envs, int n_steps, int history) {
  envs = n_envs;
  steps = n_steps;
  window = history;
  const Eigen::Index n = static_cast<Eigen::Index>(n_envs) * n_steps;
  input.resize(static_cast<Eigen::Index>(input_dim) * history, n);
  action.resize(act_dim, n);
  for (Mat<float>* m : {&log_prob, &value, &reward, &done, &advantage, &returns}) m->resize(1, n);
  last_value.resize(1, n_envs);
}

void compute_gae(PpoRollout& r, double gamma, double lambda) {
  for (int e = 0; e < r.envs; ++e) {
    double gae = 0.0;
    for (int t = r.steps - 1; t >= 0; --t) {
      const Eigen::Index i = static_cast<Eigen::Index>(t) * r.envs + e;
      const double next_value = t == r.steps - 1 ? r.last_value(0, e) : r.value(0, i + r.envs);
      const double live = 1.0 - r.done(0, i);
      const double delta = r.reward(0, i) + gamma * live * next_value - r.value(0, i);
      gae = delta + gamma * lambda * live * gae;
      r.advantage(0, i) = static_cast<float>(gae);
      r.returns(0, i) = static_cast<float>(gae + r.value(0, i));
    }
  }
}

Ppo::Ppo(const PpoConfig& config, const policy::NetworkSpec& actor, const policy::NetworkSpec& value,
         std::uint64_t seed)
    : config_(config), rng_(seed) {
  validate(config);
  if (actor.head != policy::Head::kLinear || value.head != policy::Head::kLinear || value.output_dim != 1 ||
      actor.step_input_dim != value.step_input_dim || actor.late_input_dim != 0 || value.late_input_dim != 0 ||
      actor.window != value.window) {
    throw std::invalid_argument(
        "Ppo: the actor and value networks have linear heads, no late input, the same input and window, and a "
        "1-wide value head");
  }
  const int max_batch = std::max(config.envs, config.minibatch);
  actor_ = std::make_unique<policy::Network<float>>(actor, max_batch);
  value_ = std::make_unique<policy::Network<float>>(value, max_batch);
  actor_->init(rng_);
  value_->init(rng_);
  log_std_ = Eigen::VectorXf::Constant(actor.output_dim, static_cast<float>(config.log_std_init));
  d_log_std_ = Eigen::VectorXf::Zero(actor.output_dim);
  policy::AdamConfig adam;
  adam.learning_rate = config.learning_rate;
  adam.epsilon = 1e-5;  // SB3's PPO optimizer
  actor_adam_ = std::make_unique<policy::Adam<float>>(adam, actor_->params().size());
  value_adam_ = std::make_unique<policy::Adam<float>>(adam, value_->params().size());
  std_adam_ = std::make_unique<policy::Adam<float>>(adam, log_std_.size());
  const int in = actor.step_input_dim, act = actor.output_dim;
  x_.resize(in, static_cast<Eigen::Index>(actor.window) * max_batch);
  no_late_.resize(0, max_batch);
  mean_.resize(act, max_batch);
  d_mean_.resize(act, max_batch);
  a_.resize(act, max_batch);
  for (Mat<float>* m : {&v_, &d_v_, &logp_old_, &adv_, &ret_}) m->resize(1, max_batch);
}

void Ppo::gather_windows(const Mat<float>& windows, const Eigen::Index* columns, int b) {
  const int in = actor_->spec().step_input_dim, T = actor_->spec().window;
  if (windows.rows() != static_cast<Eigen::Index>(in) * T || b > no_late_.cols()) {
    throw std::invalid_argument("Ppo: inputs of " + std::to_string(windows.rows()) + " rows for " + std::to_string(b) +
                                " samples; the networks take " + std::to_string(in) + " × " + std::to_string(T) +
                                " rows and at most " + std::to_string(no_late_.cols()));
  }
  for (int j = 0; j < b; ++j) {
    const Eigen::Index i = columns ? columns[j] : j;
    for (int t = 0; t < T; ++t) x_.col(static_cast<Eigen::Index>(t) * b + j) = windows.col(i).segment(t * in, in);
  }
}

void Ppo::sample(const Mat<float>& input, std::mt19937_64& rng, Mat<float>& action, Mat<float>& log_prob,
                 Mat<float>& value) {
  const int b = static_cast<int>(input.cols());
  gather_windows(input, nullptr, b);
  const auto x = x_.leftCols(static_cast<Eigen::Index>(actor_->spec().window) * b);
  auto mean = mean_.leftCols(b);
  actor_->forward(x, no_late_.leftCols(b), b, mean);
  value.resize(1, b);
  value_->forward(x, no_late_.leftCols(b), b, value);
  action.resize(mean.rows(), b);
  log_prob.resize(1, b);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (int j = 0; j < b; ++j) {
    double lp = 0.0;
    for (Eigen::Index k = 0; k < mean.rows(); ++k) {
      const double z = n01(rng);
      action(k, j) = static_cast<float>(mean(k, j) + std::exp(log_std_[k]) * z);
      lp += -0.5 * z * z - log_std_[k] - 0.5 * kLog2Pi;
    }
    log_prob(0, j) = static_cast<float>(lp);
  }
}

void Ppo::values(const Mat<float>& input, Mat<float>& value) {
  const int b = static_cast<int>(input.cols());
  gather_windows(input, nullptr, b);
  value.resize(1, b);
  value_->forward(x_.leftCols(static_cast<Eigen::Index>(actor_->spec().window) * b), no_late_.leftCols(b), b, value);
}

PpoStats Ppo::loss_gradients(const PpoRollout& r, const std::vector<Eigen::Index>& idx, Eigen::Index first, int n) {
  if (n < 1 || n > no_late_.cols() || first < 0 || first + n > static_cast<Eigen::Index>(idx.size())) {
    throw std::invalid_argument("Ppo: a minibatch of " + std::to_string(n) + " samples from " + std::to_string(first) +
                                " does not fit the index list of " + std::to_string(idx.size()) + " or the workspace");
  }
  const int act = static_cast<int>(mean_.rows());
  gather_windows(r.input, idx.data() + first, n);
  for (int j = 0; j < n; ++j) {
    const Eigen::Index i = idx[static_cast<std::size_t>(first + j)];
    a_.col(j) = r.action.col(i);
    logp_old_(0, j) = r.log_prob(0, i);
    adv_(0, j) = r.advantage(0, i);
    ret_(0, j) = r.returns(0, i);
  }
  auto adv = adv_.leftCols(n);
  if (config_.normalize_advantage && n > 1) {
    const float mu = adv.mean();
    const float sd = std::sqrt((adv.array() - mu).square().sum() / static_cast<float>(n - 1));  // torch's std
    adv = (adv.array() - mu) / (sd + 1e-8f);
  }
  actor_->zero_grads();
  value_->zero_grads();
  d_log_std_.setZero();
  auto mean = mean_.leftCols(n);
  auto v = v_.leftCols(n);
  const auto x = x_.leftCols(static_cast<Eigen::Index>(actor_->spec().window) * n);
  actor_->forward(x, no_late_.leftCols(n), n, mean);
  value_->forward(x, no_late_.leftCols(n), n, v);

  PpoStats s;
  const Eigen::VectorXf inv_var = (-2.0f * log_std_).array().exp();
  const double lo = 1.0 - config_.clip, hi = 1.0 + config_.clip;
  for (int j = 0; j < n; ++j) {
    double logp = 0.0;
    for (int k = 0; k < act; ++k) {
      const double d = a_(k, j) - mean(k, j);
      logp += -0.5 * d * d * inv_var[k] - log_std_[k] - 0.5 * kLog2Pi;
    }
    const double log_ratio = logp - logp_old_(0, j);
    const double ratio = std::exp(log_ratio);
    const double A = adv(0, j);
    s.policy_loss += -std::min(ratio * A, std::clamp(ratio, lo, hi) * A) / n;
    s.approx_kl += ((ratio - 1.0) - log_ratio) / n;
    const bool clipped = (A > 0 && ratio > hi) || (A < 0 && ratio < lo);
    s.clip_fraction += (std::abs(ratio - 1.0) > config_.clip ? 1.0 : 0.0) / n;
    // dL/d log π for this sample: −ρ Â / n where the unclipped term is the min, else 0.
    const double g = clipped ? 0.0 : -ratio * A / n;
    for (int k = 0; k < act; ++k) {
      const double d = a_(k, j) - mean(k, j);
      d_mean_(k, j) = static_cast<float>(g * d * inv_var[k]);               // ∂ log π / ∂μ = (a − μ)/σ²
      d_log_std_[k] += static_cast<float>(g * (d * d * inv_var[k] - 1.0));  // ∂ log π / ∂ log σ
    }
    const double err = v(0, j) - ret_(0, j);
    s.value_loss += err * err / n;
    d_v_(0, j) = static_cast<float>(config_.value_coef * 2.0 * err / n);
  }
  // Entropy of a diagonal Gaussian, Σ_k (log σ_k + ½ log 2πe): ∂H/∂ log σ_k = 1.
  s.entropy = log_std_.cast<double>().sum() + 0.5 * act * (kLog2Pi + 1.0);
  d_log_std_.array() -= static_cast<float>(config_.entropy_coef);
  actor_->backward(d_mean_.leftCols(n));
  value_->backward(d_v_.leftCols(n));
  s.loss = s.policy_loss + config_.value_coef * s.value_loss - config_.entropy_coef * s.entropy;
  return s;
}

PpoStats Ppo::minibatch_step(const PpoRollout& r, const std::vector<Eigen::Index>& idx, Eigen::Index first, int n) {
  PpoStats s = loss_gradients(r, idx, first, n);
  if (config_.max_grad_norm > 0) {
    const double norm = std::sqrt(actor_->grads().squaredNorm() + value_->grads().squaredNorm() +
                                  static_cast<double>(d_log_std_.squaredNorm()));
    if (norm > config_.max_grad_norm) {
      const float f = static_cast<float>(config_.max_grad_norm / (norm + 1e-6));
      actor_->grads() *= f;
      value_->grads() *= f;
      d_log_std_ *= f;
    }
  }
  actor_adam_->step(actor_->mutable_params(), actor_->grads());
  value_adam_->step(value_->mutable_params(), value_->grads());
  std_adam_->step(log_std_, d_log_std_);
  s.gradient_steps = 1;
  return s;
}

PpoStats Ppo::update(const PpoRollout& r) {
  const Eigen::Index total = r.size();
  std::vector<Eigen::Index> idx(static_cast<std::size_t>(total));
  std::iota(idx.begin(), idx.end(), 0);
  PpoStats sum;
  for (int epoch = 0; epoch < config_.epochs; ++epoch) {
    std::shuffle(idx.begin(), idx.end(), rng_);
    for (Eigen::Index first = 0; first < total; first += config_.minibatch) {
      const int n = static_cast<int>(std::min<Eigen::Index>(config_.minibatch, total - first));
      const PpoStats s = minibatch_step(r, idx, first, n);
      sum.policy_loss += s.policy_loss;
      sum.value_loss += s.value_loss;
      sum.entropy += s.entropy;
      sum.approx_kl += s.approx_kl;
      sum.clip_fraction += s.clip_fraction;
      ++sum.gradient_steps;
    }
  }
  const double k = static_cast<double>(std::max<std::int64_t>(1, sum.gradient_steps));
  sum.policy_loss /= k;
  sum.value_loss /= k;
  sum.entropy /= k;
  sum.approx_kl /= k;
  sum.clip_fraction /= k;
  sum.std = log_std_.array().exp().mean();
  return sum;
}

void Ppo::set_log_std(const Eigen::VectorXf& log_std) {
  if (log_std.size() != log_std_.size()) {
    throw std::invalid_argument("Ppo::set_log_std: size " + std::to_string(log_std.size()) + ", the policy has " +
                                std::to_string(log_std_.size()) + " actions");
  }
  log_std_ = log_std;
}

void Ppo::save(const std::filesystem::path& dir) const {
  std::filesystem::create_directories(dir);
  policy::save_weights(*actor_, dir / "actor.pnw");
  policy::save_weights(*value_, dir / "value.pnw");
  std::ofstream f(dir / "log_std.txt");
  for (Eigen::Index k = 0; k < log_std_.size(); ++k) f << log_std_[k] << (k + 1 < log_std_.size() ? " " : "\n");
  if (!f) throw std::runtime_error("Ppo::save: cannot write " + (dir / "log_std.txt").string());
}

}  // namespace perch::training
