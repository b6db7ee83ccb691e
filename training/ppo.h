#pragma once
// The PPO learner (Schulman et al. 2017) on perch's networks: a Gaussian policy whose mean is an
// actor network (linear head; the action flown is clipped to [−1, 1], the log-probability is the
// unclipped sample's, as Stable-Baselines3 does) with a state-independent log σ, a separate value
// network, GAE(λ) advantages (Schulman et al. 2016), and per minibatch the loss
//
//   L = −mean min(ρ Â, clip(ρ, 1 ± ε) Â) + c_v mean (V(s) − R̂)² − c_e mean H[π(·|s)],
//   ρ = π(a|s) / π_old(a|s),   R̂ = Â + V_old(s)
//
// with one Adam over all parameters and the global gradient norm clipped. The networks may be
// recurrent (the thesis' Appendix A.2, its LSTM networks of Fig. B.1): then every sample is the
// window of its last T per-step inputs, trained from a zero LSTM state, the same windows TD3
// trains on and PolicyInference runs (truncated backpropagation over T steps).
//
// Not thread-safe; update() allocates nothing after construction.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <random>

#include "policy/adam.h"
#include "policy/matrix.h"
#include "policy/network.h"
#include "training/ppo_config.h"

namespace perch::training {

using policy::Mat;

/// One rollout of T steps in E envs; column t·E + e is env e's step t.
struct PpoRollout {
  int envs = 0, steps = 0;
  int window = 1;  ///< per-step inputs per sample (the networks' window)
  /// Network input per sample: its window of per-step inputs [g; obs], oldest first, stacked
  /// into one column ((goal + obs) · window rows); window 1: just [g; obs].
  Mat<float> input;
  Mat<float> action;      ///< the unclipped Gaussian sample × T·E
  Mat<float> log_prob;    ///< 1 × T·E, log π_old(a|s)
  Mat<float> value;       ///< 1 × T·E, V_old(s_t)
  Mat<float> reward;      ///< 1 × T·E; at a truncation it also holds γ V(s_{t+1}) (SB3's rule)
  Mat<float> done;        ///< 1 × T·E, 1 where the episode ended after step t (either way)
  Mat<float> last_value;  ///< 1 × E, V(s_T) of the episodes the rollout cut
  Mat<float> advantage;   ///< 1 × T·E, filled by compute_gae
  Mat<float> returns;     ///< 1 × T·E, advantage + value

  void resize(int input_dim, int act_dim, int envs, int steps, int window = 1);
  [[nodiscard]] Eigen::Index size() const { return input.cols(); }
};

/// GAE(λ): δ_t = r_t + γ (1 − d_t) V(s_{t+1}) − V(s_t), Â_t = δ_t + γλ (1 − d_t) Â_{t+1}, per env.
void compute_gae(PpoRollout& rollout, double gamma, double lambda);

/// What one update (epochs × minibatches over a rollout) did, averaged over its gradient steps.
struct PpoStats {
  double loss = 0.0;  ///< L of the header comment
  double policy_loss = 0.0;
  double value_loss = 0.0;
  double entropy = 0.0;        ///< mean H of the Gaussian, nats
  double approx_kl = 0.0;      ///< mean (ρ − 1) − log ρ (Schulman's low-variance estimator)
  double clip_fraction = 0.0;  ///< samples whose ratio the clip held
  double std = 0.0;            ///< mean σ after the update
  std::int64_t gradient_steps = 0;
};

class Ppo {
 public:
  /// actor: input → action mean (linear head); value: input → 1 (linear head), same input dim.
  Ppo(const PpoConfig& config, const policy::NetworkSpec& actor, const policy::NetworkSpec& value, std::uint64_t seed);

  const PpoConfig& config() const { return config_; }
  /// input (stacked windows as in PpoRollout::input, B columns, B ≤ max(envs, minibatch)) → the
  /// flown sample (act × B, unclipped), its log-probability and V(s) (1 × B each).
  void sample(const Mat<float>& input, std::mt19937_64& rng, Mat<float>& action, Mat<float>& log_prob,
              Mat<float>& value);
  /// V(s) only.
  void values(const Mat<float>& input, Mat<float>& value);
  /// Epochs of minibatch steps on a rollout whose advantages compute_gae filled.
  PpoStats update(const PpoRollout& rollout);

  /// L (the header's loss) of the samples idx[first, first + n) and its gradients, left in
  /// actor().grads(), value_net().grads() and log_std_grads() (zeroed first); no step. For
  /// gradient checks and minibatch_step.
  PpoStats loss_gradients(const PpoRollout& rollout, const std::vector<Eigen::Index>& idx, Eigen::Index first, int n);
  const Eigen::VectorXf& log_std_grads() const { return d_log_std_; }
  /// Sets log σ (gradient checks); size act_dim.
  void set_log_std(const Eigen::VectorXf& log_std);

  policy::Network<float>& actor() { return *actor_; }
  policy::Network<float>& value_net() { return *value_; }
  const Eigen::VectorXf& log_std() const { return log_std_; }

  /// actor.pnw (the deterministic policy, what perch eval and the participants load),
  /// value.pnw and log_std.txt into dir (created).
  void save(const std::filesystem::path& dir) const;

 private:
  // The time-major network input (x_) of the stacked windows windows.col(columns[j]) (columns
  // null: 0..b−1).
  void gather_windows(const Mat<float>& windows, const Eigen::Index* columns, int b);
  // loss_gradients, the global norm clip and one Adam step.
  PpoStats minibatch_step(const PpoRollout& rollout, const std::vector<Eigen::Index>& idx, Eigen::Index first, int n);

  PpoConfig config_;
  std::unique_ptr<policy::Network<float>> actor_, value_;
  Eigen::VectorXf log_std_, d_log_std_;
  std::unique_ptr<policy::Adam<float>> actor_adam_, value_adam_, std_adam_;
  std::mt19937_64 rng_;
  // Workspaces for at most max(envs, minibatch) samples.
  Mat<float> x_, no_late_, mean_, v_, d_mean_, d_v_;
  Mat<float> a_, logp_old_, adv_, ret_;
};

}  // namespace perch::training
