#pragma once
// Parameter-space noise (Plappert et al. 2018; thesis Appendix B.2): explore with a copy of the
// actor whose weights are perturbed by N(0, σ²), and adapt σ so that the perturbed policy's
// actions differ from the clean ones by about δ (eq. B.1–B.2).

#include <random>

#include "policy/matrix.h"
#include "policy/network.h"

namespace perch::policy {

struct ParamNoiseConfig {
  double initial_sigma = 0.2;  ///< σ_0 (Table A.1 "Exploration Noise": 0.2), > 0
  double delta = 0.2;          ///< δ, target action distance; the thesis takes δ = σ (App. B.2), > 0
  double alpha = 1.01;         ///< scaling factor α > 1 (Plappert et al.: 1.01)
};

/// Throws std::invalid_argument naming the bad field and value.
void validate(const ParamNoiseConfig& config);

/// perturbed.params = actor.params + σ·N(0, 1) on perturbable tensors (Dense and LSTM weights and
/// biases); LayerNorm gains and biases are copied unchanged (Plappert et al.).
template <class S>
void perturb(const Network<S>& actor, S sigma, std::mt19937_64& rng, Network<S>& perturbed);

/// eq. B.2: d(π, π̃) = sqrt(mean over action dims and samples of (π(s) − π̃(s))²).
/// Both are act_dim × N.
template <class S>
S action_distance(CRef<S> clean, CRef<S> perturbed);

/// The adaptive scale σ_k of eq. B.1.
class AdaptiveParamNoise {
 public:
  explicit AdaptiveParamNoise(const ParamNoiseConfig& config);
  double sigma() const { return sigma_; }
  /// eq. B.1: σ ← α σ if d ≤ δ, else σ / α.
  void adapt(double distance);

 private:
  ParamNoiseConfig config_;
  double sigma_;
};

}  // namespace perch::policy
