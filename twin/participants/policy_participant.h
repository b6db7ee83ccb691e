#pragma once
// The policy participant (`perch policy`, design.md §6): the trained actor (policy/
// policy_inference.h through training::ActorRunner, exactly as the benchmark feeds it) behind DDS.
//
//   in   rt/<ns>/perch/drone_state   (DroneState_, every physics step k)
//        rt/<ns>/perch/landing_goal  (LandingGoal_, latched: g = [p_g, ṗ_g, z_g, ω_g])
//        rt/perch/policy_weights     (PolicyWeights_, latched: newer weights from a trainer)
//   out  rt/<ns>/perch/position_setpoint (PositionSetpoint_ of step k on every policy tick)
//
// A policy tick is a physics step k with k mod N == 0, N = round(1 / (policy_rate · physics_dt))
// of the task config that trained the weights (training/landing_task.cpp). On a tick it builds
// the landing task's observation (LandingTask::spec().observe of the features
// [p, v, q (w, x, y, z), ω, a_{t−1}] and the goal), runs the deterministic actor, clips a and maps
// it to the held position setpoint (control/policy_action.h) at state k.
//
//   lockstep  — every tick is answered, in order; waits block on a WaitSet (no busy-wait).
//   realtime  — acts on the newest state once at least N steps passed since its last tick.
//
// Weights: a PolicyWeights_ is swapped in (between ticks: the loop is one thread) only if its
// version is newer, its header matches the running network and the blob is a valid weights file
// of it (twin/dds/policy_weights_message.h); otherwise the reason is logged and counted. Recurrent
// actors restart their input window at a swap (the new weights never saw the old window).

#include <cstdint>
#include <string>

#include "training/rollout.h"

namespace perch::twin {

class ShutdownSignal;

struct PolicyParticipantOptions {
  std::string ns = "twin0";           ///< namespace of the twin set
  int domain_id = 0;                  ///< DDS domain, 0..232
  std::string weights;                ///< actor weights file (docs/networks.md)
  std::string task_config;            ///< training config TOML; "": the one that trained the weights
                                      ///< (training::task_config_for_weights)
  std::uint64_t weights_version = 1;  ///< version of the file's weights (DDS weights must be newer)
  bool lockstep = true;               ///< answer every tick in order (false: real time, newest state)
  double wait_timeout_s = 10.0;       ///< lockstep: give up waiting for an episode's goal, s (exit 2)
  /// A set that feeds a trainer explores as in-process rollouts do (training/rollout.h): Gaussian
  /// noise on each action and, with parameter_noise_sigma > 0, a perturbed actor drawn afresh each
  /// episode. Default: none, the deterministic actor.
  training::ExplorationNoise exploration;
  /// Fly each new episode with the exploration the trainer asks for (TrainerDemand_: its annealed
  /// action noise, adapted parameter-noise σ, uniform warm-up and noise-free share, the coin drawn
  /// here), as the in-process trainer's episodes; `exploration` until a demand has arrived.
  bool exploration_from_trainer = false;
  std::uint64_t exploration_seed = 0;  ///< seed of the exploration draws

  /// Throws std::invalid_argument naming the bad field and value.
  void validate() const;
};

/// Runs until a signal (exit 128 + sig) or a lockstep wait times out (exit 2). Throws
/// policy::WeightFileError / std::runtime_error for a bad weights file or task config.
[[nodiscard]] int run_policy_participant(const PolicyParticipantOptions& options, ShutdownSignal& shutdown);

struct WeightsPublishOptions {
  int domain_id = 0;          ///< DDS domain, 0..232
  std::string weights;        ///< weights file to publish
  std::uint64_t version = 2;  ///< version to publish it as, ≥ 1
  int expected_readers = 1;   ///< wait for this many policy participants to match, ≥ 0
  double timeout_s = 15.0;    ///< give up (exit 3) if they do not match and acknowledge, s

  void validate() const;
};

/// `perch publish-weights`: publishes one weights file on rt/perch/policy_weights, waits
/// until `expected_readers` readers matched and acknowledged it, exits 0 (3 on timeout).
[[nodiscard]] int publish_weights_file(const WeightsPublishOptions& options, ShutdownSignal& shutdown);

}  // namespace perch::twin
