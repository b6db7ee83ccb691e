#pragma once
// Episodes flown by twin sets over DDS (twin/dds/episode_stream.h) turned into the trainer's replay
// rows (training/episode.h), the way the in-process rollout (training/rollout.cpp on
// training/landing_task.cpp) records them, so that TD3 + HER (thesis Alg. 4–5) learn from them
// unchanged:
//
//   ticks      policy tick t is physics step k = t·N, N = round(1 / (policy_rate_hz · physics_dt_s))
//              from the task config (design.md §5: 10 steps of 2 ms at 50 Hz)
//   features   column t = [p, v, q (w, x, y, z), ω, a_{t−1}, t / policy_rate_hz] of the streamed
//              state at step t·N (LandingFeatures; a_{−1} = 0 and clock 0: a fresh start)
//   action     column t = a_t: the policy's action of step t·N when the set has a policy
//              (RotorCommand_ echoes it, has_action); otherwise — control's goal setpoints — the
//              action that asks for the same position setpoint at that state,
//              a = clip((p − p_des)_{y,z} / s) (control::setpoint_to_action, thesis §6.1.3). That is
//              exact for the position error the controller saw; the goal controller also holds a
//              goal x and yaw, which the learning action cannot express (documented in docs/dds.md)
//   achieved   column t = [p, ṗ, z_B, ω] of the same state (training::achieved_goal, eq. 6.1)
//   goal       the episode's LandingGoal_ as announced in EpisodeEvent_ STARTED [p, ṗ, z, ω]
//   privileged μ of EpisodeEvent_ STARTED (the omniscient critic, thesis §3.1.2)
//   context    [plate angle]
//   end        cut where the in-process learning rollout would have stopped, checked after every
//              physics step as LandingTask::step does: any contact, the forbidden sphere, out of
//              bounds → kTerminal; the sparse reward reached at a tick → stop (goal terminal via
//              GoalTaskSpec::goal_is_terminal, Episode::end stays kTruncated as run_episode leaves
//              it); the task's time limit in ticks → kTruncated. A stream that ends first (the
//              twin's own time limit or judge) ends the episode at its last full tick, kTruncated
//              (that state itself was not terminal).
//
// DDS-free apart from the collected message types; pure functions of the collected episode.

#include <cstdint>
#include <string>

#include "training/episode.h"
#include "training/training_config.h"
#include "twin/dds/episode_stream.h"

namespace perch::twin {

/// Physics steps per policy tick of a task config (≥ 1).
[[nodiscard]] int policy_period_steps(const training::TaskConfig& task);

/// One converted episode.
struct SourcedEpisode {
  training::Episode episode;
  bool goal_reached = false;     ///< the sparse reward was 1 at a tick (run_episode's goal_reached)
  std::uint64_t steps_used = 0;  ///< streamed physics steps 0..steps_used−1 that the rows cover
};

class DdsEpisodeSource {
 public:
  /// The task config the trainer learns (ticks, limits, action scale, tolerances).
  explicit DdsEpisodeSource(const training::TaskConfig& task);

  /// Converts one collected episode. Returns "" and fills `out`, or the reason the episode is
  /// rejected (naming the set, the episode and the bad value): a benchmark episode (the perch
  /// commit armed: perch twin --learning-episodes flies the learning ones), steps out of order or missing,
  /// a step count that disagrees with FINISHED, non-finite values, an action outside [−1, 1],
  /// μ of another length or order than physics::DynamicsParams, no goal, a plate angle out of
  /// (−π/2, π/2), fewer than one full policy tick. Never throws for a bad episode.
  /// `tolerance_scale`: the learning goal's position and velocity tolerances × this where the
  /// episode is cut at the goal (the tolerance curriculum, TaskConfig::tolerance_scale_final, at
  /// the trainer's progress: LandingTask::set_progress).
  [[nodiscard]] std::string convert(const CollectedEpisode& in, SourcedEpisode& out,
                                    double tolerance_scale = 1.0) const;

  [[nodiscard]] int period_steps() const { return period_; }

 private:
  training::TaskConfig task_;
  int period_ = 1;
  int max_ticks_ = 1;
};

}  // namespace perch::twin
