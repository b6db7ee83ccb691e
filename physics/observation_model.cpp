#include "physics/observation_model.h"

#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

namespace perch::physics {

void ObservationModel::reset(const DynamicsParams& mu, const RigidBodyState& s0) {
  if (mu.latency_steps < 0) {
    throw std::invalid_argument("observation model: latency_steps must be >= 0, got " +
                                std::to_string(mu.latency_steps));
  }
  mu_ = mu;
  delay_line_.assign(static_cast<size_t>(mu.latency_steps) + 1, s0);
  head_ = 0;
}

RigidBodyState ObservationModel::observe(const RigidBodyState& truth, std::mt19937_64& rng) {
  // Delay line: overwrite the oldest slot with the newest state; the oldest remaining is the output.
  const size_t n = delay_line_.size();
  head_ = (head_ + 1) % n;
  delay_line_[head_] = truth;
  RigidBodyState out = delay_line_[(head_ + 1) % n];

  // White noise; attitude noise as a small body-frame rotation exp(δθ).
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::Vector3d n_p, n_v, n_q, n_w;
  for (Eigen::Vector3d* v : {&n_p, &n_v, &n_q, &n_w}) {
    for (int i = 0; i < 3; ++i) (*v)[i] = normal(rng);
  }
  out.p_WB_W += mu_.position_noise_std_m * n_p;
  out.v_WB_W += mu_.velocity_noise_std_mps * n_v;
  const Eigen::Vector3d dtheta = mu_.attitude_noise_std_rad * n_q;
  if (dtheta.norm() > 0.0) {
    out.q_WB = (out.q_WB * Eigen::Quaterniond(Eigen::AngleAxisd(dtheta.norm(), dtheta.normalized()))).normalized();
  }
  out.w_WB_B += mu_.rate_noise_std_radps * n_w;
  return out;
}

void ObservationChannel::reset(const DynamicsParams& mu, const RigidBodyState& s0, std::uint64_t seed) {
  model_.reset(mu, s0);
  rng_.seed(seed);
  observed_ = s0;
  passes_truth_ = mu.latency_steps == 0 && mu.position_noise_std_m == 0.0 && mu.velocity_noise_std_mps == 0.0 &&
                  mu.attitude_noise_std_rad == 0.0 && mu.rate_noise_std_radps == 0.0;
}

void ObservationChannel::push(const RigidBodyState& truth) {
  if (!passes_truth_) observed_ = model_.observe(truth, rng_);
}

}  // namespace perch::physics
