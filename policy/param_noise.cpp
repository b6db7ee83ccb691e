#include "policy/param_noise.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace perch::policy {

void validate(const ParamNoiseConfig& c) {
  auto fail = [](const std::string& what, double v) {
    throw std::invalid_argument("parameter noise: " + what + ", got " + std::to_string(v));
  };
  if (!(c.initial_sigma > 0)) fail("initial_sigma must be > 0", c.initial_sigma);
  if (!(c.delta > 0)) fail("delta must be > 0", c.delta);
  if (!(c.alpha > 1)) fail("alpha must be > 1", c.alpha);
}

template <class S>
void perturb(const Network<S>& actor, S sigma, std::mt19937_64& rng, Network<S>& perturbed) {
  perturbed.copy_params_from(actor);
  std::normal_distribution<double> n01(0.0, 1.0);
  S* p = perturbed.mutable_params().data();
  for (const ParameterSlot& slot : actor.layout().slots()) {
    if (!slot.perturbable) continue;
    const std::int64_t end = slot.offset + static_cast<std::int64_t>(slot.rows) * slot.cols;
    for (std::int64_t i = slot.offset; i < end; ++i) p[i] += sigma * static_cast<S>(n01(rng));
  }
}

template <class S>
S action_distance(CRef<S> clean, CRef<S> perturbed) {
  if (clean.rows() != perturbed.rows() || clean.cols() != perturbed.cols() || clean.size() == 0)
    throw std::invalid_argument("action_distance: shapes differ or are empty");
  // eq. B.2.
  return std::sqrt((clean - perturbed).squaredNorm() / static_cast<S>(clean.size()));
}

AdaptiveParamNoise::AdaptiveParamNoise(const ParamNoiseConfig& config)
    : config_((validate(config), config)), sigma_(config.initial_sigma) {}

void AdaptiveParamNoise::adapt(double distance) {
  // eq. B.1: grow while the perturbed policy stays within δ of the clean one, else shrink.
  if (distance <= config_.delta) {
    sigma_ *= config_.alpha;
  } else {
    sigma_ /= config_.alpha;
  }
}

template void perturb<float>(const Network<float>&, float, std::mt19937_64&, Network<float>&);
template void perturb<double>(const Network<double>&, double, std::mt19937_64&, Network<double>&);
template float action_distance<float>(CRef<float>, CRef<float>);
template double action_distance<double>(CRef<double>, CRef<double>);

}  // namespace perch::policy
