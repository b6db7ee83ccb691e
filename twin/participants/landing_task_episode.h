#pragma once
// The landing task's benchmark episode as the twin participant flies it (`perch twin
// --task-config`), so that an episode over DDS reproduces the in-process
// training::run_benchmark_episode (LandingTask, Mode::kBenchmark) from the same seed:
//
//   - twin settings of LandingTask's constructor: airframe, physics dt, time limit = episode
//     time + run-on, judge out-of-bounds distance, motors idle after a feet-first touchdown;
//   - the start of run_benchmark_episode: LandingTask::sample_start(std::mt19937_64(seed), angle)
//     (start pose, μ, goal), the plate set to that angle;
//   - the perch commit of LandingTask::step (TaskConfig::commit_at_goal): the first time the
//     sparse goal is reached in flight at the end of a policy step (no camera contact, no
//     touchdown yet), every later physics step gets the idle command, whatever control sends.
// No DDS here: the twin participant calls these.

#include <cstdint>

#include <Eigen/Core>

#include "physics/dynamics_params.h"
#include "physics/rigid_body_state.h"
#include "physics/twin.h"
#include "training/landing_goal.h"
#include "training/training_config.h"

namespace perch::twin {

/// The twin's physics options for a task (LandingTask's constructor).
[[nodiscard]] physics::TwinOptions task_twin_options(const training::TaskConfig& task);


/// Everything that starts one benchmark episode.
struct TaskEpisodeStart {
  physics::RigidBodyState s0;     ///< start state (hovering at rest)
  physics::DynamicsParams mu;     ///< dynamics of the episode (nominal unless randomize_dynamics)
  double plate_angle_rad = 0.0;   ///< incline, rad
  training::Goal goal = training::Goal::Zero();  ///< g = [p_g, ṗ_g, z_g, ω_g]
  std::uint64_t max_physics_steps = 0;  ///< the benchmark's policy-step cap × N
};

/// The start run_benchmark_episode draws for `seed` at `angle_rad` (< 0: drawn from the task's
/// range, as LandingTask::sample_start does). Builds a LandingTask (a Bullet world) to draw it.
[[nodiscard]] TaskEpisodeStart task_episode_start(const training::TaskConfig& task, double angle_rad,
                                                  std::uint64_t seed);

/// LandingTask::step's perch commit, for a twin stepped one physics step at a time.
class PerchCommit {
 public:
  /// Inactive: never commits.
  PerchCommit() = default;
  /// Arms the commit for an episode towards `goal` (inactive if !task.commit_at_goal).
  PerchCommit(const training::TaskConfig& task, const training::Goal& goal, const physics::Airframe& airframe);

  /// After every physics step: notes camera contact; at the end of a policy step (the twin's
  /// step index a multiple of N) checks the goal as LandingTask::step does.
  void after_step(const physics::Twin& twin);
  [[nodiscard]] bool committed() const { return committed_; }
  /// Every rotor at its minimum speed: the command once committed.
  [[nodiscard]] const Eigen::VectorXd& idle_command() const { return idle_; }

 private:
  bool active_ = false;
  bool committed_ = false;
  bool camera_touched_ = false;
  std::uint64_t period_steps_ = 1;
  training::Goal goal_ = training::Goal::Zero();
  training::GoalTolerance tolerance_;
  Eigen::VectorXd idle_;
};

}  // namespace perch::twin
