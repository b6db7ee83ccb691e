#pragma once
// The twin's side of the episode stream (issue 18, docs/dds.md): every step it flies, with its
// episode's start (seed, μ, goal) and end (outcome), to any trainer on the domain. On a DDS
// participant of its own, apart from the twin's flight participant: a trainer that (re)joins is
// sent the stream's whole history (up to 32768 samples) under its writer's lock, and when the stream
// shared the flight participant, the receive thread that brings rotor commands waited on that lock
// too. Lockstep then stalled for 0.3–0.6 s on the 2-core machine (tests/cluster, case kill-trainer),
// once in CI past the 10 s lockstep timeout. Now only the step that writes waits.

#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "physics/dynamics_params.h"
#include "physics/landing_judge.h"
#include "twin/dds/dds_convert.h"
#include "twin/dds/dds_participant.h"
#include "twin/dds/episode_stream.h"

namespace perch::twin {

class TwinEpisodeStream {
 public:
  /// A participant "perch_twin_<ns>_stream" in `domain_id` (the twin's role, profile and discovery).
  TwinEpisodeStream(int domain_id, const std::string& ns);

  /// Trainers matched on both stream topics.
  [[nodiscard]] int matched_trainers() const { return writer_.matched_trainers(); }

  /// EPISODE_STARTED (seed, μ, plate angle and goal; whether the perch commit is armed; the seed
  /// of μ's observation channel). Warns when it was not written.
  void start(std::uint64_t episode_id, std::uint64_t seed, const physics::DynamicsParams& mu,
             const perch_msgs::msg::dds_::LandingGoal_& goal, bool perch_commit, std::uint64_t observation_seed);
  /// One step: state k as published, the rotor command applied from k to k+1, and the command
  /// message behind it (null: the twin flew the step itself). Warns when it was not written.
  void step(const DroneStateMsg& state, const Eigen::VectorXd& rotor_command, const RotorCommandMsg* cmd);
  /// EPISODE_FINISHED after `step_count` steps. Warns when it was not written.
  void end(std::uint64_t episode_id, std::uint64_t step_count, const std::string& outcome,
           const physics::JudgeReport& judge);
  /// Before the participant goes away: waits until `expected_trainers` trainers are matched (one
  /// that was away past its lease matches again) and every matched one acknowledged everything,
  /// for at most 5 s in all; warns when they did not.
  void flush(int expected_trainers);

 private:
  std::string ns_;
  DdsParticipant dds_;
  EpisodeStreamWriter writer_;
  EpisodeStepMsg step_msg_;  // reused: no allocation per step
};

}  // namespace perch::twin
