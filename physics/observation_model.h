#pragma once
// The observation channel of μ (thesis §3.1.1): what a state estimator would hand the policy —
// the true state delayed by latency_steps physics steps, plus white noise on position, velocity,
// attitude and rate. The twin's state() stays the truth; training and the twin participant pass
// it through this model when μ asks for noise or latency.

#include <cstdint>
#include <random>
#include <vector>

#include "physics/dynamics_params.h"
#include "physics/rigid_body_state.h"

namespace perch::physics {

class ObservationModel {
 public:
  /// Takes μ's noise and latency and fills the delay line with s0 (so the first observations
  /// are the initial state, as a freshly started estimator would report). Allocates.
  void reset(const DynamicsParams& mu, const RigidBodyState& s0);

  /// Pushes this step's true state and returns the observation: the state latency_steps steps
  /// ago, with noise. Draws exactly 12 standard normals from rng per call (whatever μ), so the
  /// RNG stream does not depend on μ. No allocation.
  [[nodiscard]] RigidBodyState observe(const RigidBodyState& truth, std::mt19937_64& rng);

  [[nodiscard]] int latency_steps() const { return static_cast<int>(delay_line_.size()) - 1; }

 private:
  DynamicsParams mu_;
  std::vector<RigidBodyState> delay_line_;  // ring buffer of latency_steps + 1 states
  size_t head_ = 0;                         // slot of the newest state
};

/// μ's observation channel over one episode: the model with its own noise stream, and the truth
/// passed through untouched (no draws) when μ asks for neither noise nor latency. Training
/// (training/landing_task.cpp) and the twin participant (observed_state) use it alike.
class ObservationChannel {
 public:
  /// A new episode from s0 under μ, its noise drawn from a generator seeded with `seed`.
  void reset(const DynamicsParams& mu, const RigidBodyState& s0, std::uint64_t seed);
  /// After every physics step, with the new true state.
  void push(const RigidBodyState& truth);
  /// What is observed now, `truth` being the current true state.
  [[nodiscard]] const RigidBodyState& observed(const RigidBodyState& truth) const {
    return passes_truth_ ? truth : observed_;
  }
  /// μ has no noise and no latency: observed() is the truth.
  [[nodiscard]] bool passes_truth() const { return passes_truth_; }

 private:
  ObservationModel model_;
  std::mt19937_64 rng_;
  RigidBodyState observed_;
  bool passes_truth_ = true;
};

}  // namespace perch::physics
