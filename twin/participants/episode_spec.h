#pragma once
// What starts one twin episode (design.md §6): a TwinControl_ RESET from a trainer or tool, or a
// self-driven episode of `perch twin --episodes N` (with --task-config, the landing benchmark's
// episode for that seed, training/landing_rules.h).

#include <cstdint>
#include <optional>
#include <string>

#include "perch_msgs/LandingGoal.h"
#include "perch_msgs/TwinControl.h"
#include "physics/dynamics_params.h"
#include "physics/rigid_body_state.h"
#include "training/landing_goal.h"
#include "training/training_config.h"

namespace perch::physics {
class Twin;
}

namespace perch::twin {

struct EpisodeSpec {
  std::uint64_t episode_id = 0;
  std::uint64_t seed = 0;
  bool randomize = false;
  std::uint64_t max_steps = 0;  ///< 0: the twin's time limit only
  physics::RigidBodyState s0;
  std::optional<double> plate_angle_rad;
  /// Goal; when absent, the landing point of the plate with z along its normal, at rest.
  std::optional<perch_msgs::msg::dds_::LandingGoal_> goal;
  std::optional<physics::DynamicsParams> mu;  ///< given μ (task episodes) instead of a draw
  std::optional<training::Goal> task_goal;  ///< task episodes: the goal of the perch commit or the learning end
  bool learning = false;                    ///< a task's learning episode (no perch commit; training::LearningEnd)
  /// Task episodes: the seed of μ's observation noise, as the in-process episode draws it
  /// (training::observation_seed); otherwise observation_seed_of_episode(seed).
  std::optional<std::uint64_t> observation_seed;
};

/// Self-driven episode i (0-based): id i + 1, seed + i, at rest at `start_p_WB_W`; with a task,
/// the benchmark episode's start, μ, goal, perch commit and step cap at `plate_angle_rad` (< 0:
/// drawn) — with `learning`, the same start, μ and goal as the learning task flies them: no perch
/// commit, and steps to one past the learning time limit (the last tick's end state is streamed).
[[nodiscard]] EpisodeSpec self_driven_spec(int i, std::uint64_t seed, bool randomize,
                                           const Eigen::Vector3d& start_p_WB_W,
                                           const std::optional<training::TaskConfig>& task, double plate_angle_rad,
                                           bool learning = false);

/// The episode's μ: the given one, a draw from `seed` over the whole randomization range, or
/// the nominal one.
[[nodiscard]] physics::DynamicsParams episode_mu(const EpisodeSpec& spec);

/// The episode's goal as published: the spec's, or the landing point of `twin`'s plate (feet on
/// its centre) with z along its normal, at rest; with the episode id and the plate angle.
[[nodiscard]] perch_msgs::msg::dds_::LandingGoal_ episode_goal(const EpisodeSpec& spec, const physics::Twin& twin);

/// A RESET's episode: returns it, or sets `why` (naming the bad field) and returns nothing.
/// `last_reset_id`: episodes must come in increasing order.
[[nodiscard]] std::optional<EpisodeSpec> reset_spec(const perch_msgs::msg::dds_::TwinControl_& reset,
                                                    std::size_t rotor_count, std::uint64_t last_reset_id,
                                                    std::string& why);

}  // namespace perch::twin
