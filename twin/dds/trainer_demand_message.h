#pragma once
// TrainerDemand_ (idl/TrainerDemand.idl): what a DDS trainer asks of its twin sets — data or not
// now, and the exploration of the episodes it wants — and how a policy participant turns it into
// one episode's exploration. DDS-free apart from the generated message type.

#include <random>
#include <string>

#include "perch_msgs/TrainerDemand.h"
#include "training/rollout.h"

namespace perch::twin {

using TrainerDemandMsg = perch_msgs::msg::dds_::TrainerDemand_;

/// The demand of a trainer at `updates` updates and `policy_steps` policy steps learned from,
/// waiting for data or not, whose new episodes fly with `exploration` (Trainer::exploration_at),
/// a `noise_free_probability` share of them with the deterministic actor, judged at the learning
/// goal's `tolerance_scale` (training::curriculum_tolerance_scale at the trainer's progress).
[[nodiscard]] TrainerDemandMsg to_message(std::int64_t updates, std::int64_t policy_steps, bool more_data,
                                          const training::ExplorationNoise& exploration, double noise_free_probability,
                                          double tolerance_scale);

/// Empty if the demand is valid; otherwise what is wrong, naming the field and value (noise
/// levels finite and >= 0, probabilities in [0, 1], the tolerance scale finite and > 0).
[[nodiscard]] std::string check(const TrainerDemandMsg& msg);

/// One new episode's exploration under a (checked) demand, drawn as the in-process trainer draws
/// it (Trainer::exploration_noise): uniform warm-up episodes are never noise-free; otherwise the
/// noise-free coin, then the demand's noise.
[[nodiscard]] training::ExplorationNoise episode_exploration(const TrainerDemandMsg& msg, std::mt19937_64& rng);

}  // namespace perch::twin
