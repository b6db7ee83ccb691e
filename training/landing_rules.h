#pragma once
// The landing task's rules, in one place (design.md §5, thesis §6.1.3). training::LandingTask
// runs them in-process; the DDS participants (twin/participants/) and the DDS episode source
// (twin/trainer/) call the same functions, so a DDS episode equals an in-process one because both
// run this code, not because two copies agree. No DDS, no Bullet world: pure functions of the task
// config, the airframe, the plate and the state.
//
//   ticks        a policy step holds its setpoint for N = round(1 / (policy_rate · dt)) physics steps
//   features     [p (3), v (3), q_WB (w, x, y, z) (4), ω (3), a_{t−1} (2), t (1)] = 16: the goal-free
//                state HER rebuilds observations from (LandingFeatures)
//   observation  s = [p − p_g, v, z_B, y_B, ω_B, a_{t−1}, t / episode_time] = 18 (landing_observation)
//   goal         g = [p_g, ṗ_g = 0, z_g = plate normal, ω_g = 0]; p_g is the body origin with the
//                feet on the plate centre and z_B along the normal (physics::landing_point_W)
//   start        hovering at rest at (0, 0, start_height) ± start_jitter per axis, μ drawn
//   terminal     (learning) any contact, the forbidden sphere of radius R tangent under the landing
//                point (centre p_P − R·n), out_of_bounds_m from the start, a twin that ended
//   perch commit (benchmark) the first time the sparse goal is met in flight at the end of a policy
//                step, the motors are cut to idle for the rest of the episode (PerchCommit)

#include <cstdint>
#include <optional>
#include <random>
#include <string>

#include <Eigen/Core>

#include "control/geometric_controller.h"
#include "control/policy_action.h"
#include "physics/airframe.h"
#include "physics/dynamics_params.h"
#include "physics/rigid_body_state.h"
#include "physics/scene.h"
#include "physics/twin.h"
#include "training/goal_env.h"
#include "training/landing_goal.h"
#include "training/training_config.h"

namespace perch::training {

/// Feature layout of the landing task (Episode::features rows).
struct LandingFeatures {
  static constexpr int kPosition = 0;
  static constexpr int kVelocity = 3;
  static constexpr int kQuaternion = 6;  ///< w, x, y, z
  static constexpr int kAngularVelocity = 10;
  static constexpr int kPrevAction = 13;
  static constexpr int kTime = 15;  ///< time since the episode start, s (policy steps / policy rate)
  static constexpr int kDim = 16;
};
inline constexpr int kLandingObsDim = 18;
/// Residual mode (TaskConfig::residual): the features and the observation end with the
/// perching demonstrator's action a_demo in that state (2 values).
inline constexpr int kResidualFeatureDim = LandingFeatures::kDim + 2;
inline constexpr int kResidualObsDim = kLandingObsDim + 2;

/// Learning rollouts end at contact and in the forbidden sphere; the benchmark lets the judge
/// watch the touchdown and the run-on after it.
enum class TaskMode { kLearning, kBenchmark };

// --- Derived numbers --------------------------------------------------------------------------

/// Physics steps per policy step, N = round(1 / (policy_rate · dt)) ≥ 1.
[[nodiscard]] int physics_steps_per_action(const TaskConfig& task);
/// Policy steps before the time limit: episode_time · rate (≥ 1); the benchmark adds the run-on.
[[nodiscard]] int max_policy_steps(const TaskConfig& task, TaskMode mode);
/// The twin's physics options: dt, time limit = episode time + run-on, the judge's out-of-bounds
/// distance, motors idle after a feet-first touchdown.
[[nodiscard]] physics::TwinOptions task_twin_options(const TaskConfig& task);
/// The airframe's shipped gains with the task's tilt limit (TaskConfig::max_tilt_rad: the learning
/// action needs tilts up to the steepest benchmark plate, π/3). Throws on bad gains.
[[nodiscard]] control::GeometricControllerParams task_controller_params(const TaskConfig& task);
/// PX4's cascade for task.controller = "px4": PX4 v1.15's defaults with MPC_TILTMAX_AIR =
/// task.max_tilt_rad.
[[nodiscard]] control::Px4ControllerParams task_px4_controller_params(const TaskConfig& task);
/// The learning action's parameters: s = action_scale_m (control/policy_action.h, §6.1.3), validated.
[[nodiscard]] control::PolicyActionParams task_action_params(const TaskConfig& task);
/// The episode clock after `policy_steps` policy steps, s (the feature kTime).
[[nodiscard]] double episode_clock_s(const TaskConfig& task, std::uint64_t policy_steps);

// --- Goal, features, observation ---------------------------------------------------------------

/// The goal of an incline (default scene, plate at `angle_rad`): p_g = the landing point of the
/// airframe, z_g = the plate normal, ṗ_g = ω_g = 0.
[[nodiscard]] Goal landing_goal(const physics::Airframe& airframe, double angle_rad);
/// The features of a state (LandingFeatures layout).
[[nodiscard]] Eigen::VectorXd landing_features(const physics::RigidBodyState& state, const Eigen::Vector2d& a_prev,
                                               double time_s);
/// The state a feature vector describes (the quaternion normalized).
[[nodiscard]] physics::RigidBodyState state_from_features(const Eigen::Ref<const Eigen::VectorXd>& features);
/// The observation of features `f` towards goal `g` (kLandingObsDim values into `obs`).
void landing_observation(const Eigen::Ref<const Eigen::VectorXd>& f, const Eigen::Ref<const Eigen::VectorXd>& g,
                         double episode_time_s, Eigen::Ref<Eigen::VectorXd> obs);

/// The features' and the observation's sizes for the task (residual or not).
[[nodiscard]] int landing_feature_dim(const TaskConfig& task);
[[nodiscard]] int landing_obs_dim(const TaskConfig& task);
/// The features of a task's state (landing_feature_dim values): landing_features, then in residual
/// mode the demonstrator's action a_demo in that state (ignored otherwise).
[[nodiscard]] Eigen::VectorXd task_features(const TaskConfig& task, const physics::RigidBodyState& state,
                                            const Eigen::Vector2d& a_prev, double time_s,
                                            const Eigen::Vector2d& a_demo);
/// The observation of a task's features (landing_feature_dim values) towards `g`: landing_observation,
/// then in residual mode the demonstrator's action of the features' last two values.
void task_observation(const TaskConfig& task, const Eigen::Ref<const Eigen::VectorXd>& f,
                      const Eigen::Ref<const Eigen::VectorXd>& g, Eigen::Ref<Eigen::VectorXd> obs);
/// The task's perching demonstrator (control/perching_demonstrator.h): its plan parameters, the
/// task's controller gains and action, the airframe's mass. Throws on bad parameters.
[[nodiscard]] control::PerchingDemonstrator task_perching_demonstrator(const TaskConfig& task,
                                                                       const physics::Airframe& airframe);
/// Residual policy learning's action: clip(a_demo + scale · clip(a_π)) into [−1, 1]².
[[nodiscard]] Eigen::Vector2d residual_action(const Eigen::Vector2d& a_demo, const Eigen::Vector2d& a_policy,
                                              double scale);

// --- Learning reward ---------------------------------------------------------------------------

/// The learning reward's tolerances: the contract's, with position and velocity × `tolerance_scale`
/// (the tolerance curriculum, TaskConfig::tolerance_scale_final: these two set how hard the perch
/// commit drops the drone; tilt and rate keep the contract's).
[[nodiscard]] GoalTolerance learning_goal_tolerance(const TaskConfig& task, double tolerance_scale);
/// The tolerance curriculum's scale at training progress f in [0, 1] (clamped): 1 at the start,
/// task.tolerance_scale_final at the end, linear between.
[[nodiscard]] double curriculum_tolerance_scale(const TaskConfig& task, double f);
/// The sparse learning reward (eq. 6.1–6.2) of `achieved` towards `desired` under
/// learning_goal_tolerance, and with task.commit_drop_speed_mps > 0 only where the perch commit's
/// idle drop would meet the plate no faster than that (commit_drop_speed). 1 or 0. The benchmark
/// never uses it: it judges the contract (sparse_reward with task.tolerance).
[[nodiscard]] double learning_reward(const TaskConfig& task, const Eigen::Ref<const Eigen::VectorXd>& achieved,
                                     const Eigen::Ref<const Eigen::VectorXd>& desired, double tolerance_scale);

/// Whether `achieved` ends a learning episode towards `desired` as a failure: with
/// task.commit_drop_speed_mps > 0, a state inside the contract's goal box, where the benchmark's
/// perch commit fires, whose drop would be harder than the limit. A soft state in the box outside
/// the (curriculum-scaled) learning tolerances goes on. false when the rule is off.
[[nodiscard]] bool learning_goal_ends(const TaskConfig& task, const Eigen::Ref<const Eigen::VectorXd>& achieved,
                                      const Eigen::Ref<const Eigen::VectorXd>& desired);

// --- Start -------------------------------------------------------------------------------------

/// Draws an episode start: the incline (from the task's range when `angle_rad` < 0), the start
/// position's jitter, then μ (nominal unless task.randomize_dynamics), in that order from `rng`.
[[nodiscard]] EpisodeStart sample_landing_start(const TaskConfig& task, const physics::Airframe& airframe,
                                                std::mt19937_64& rng, double angle_rad);

/// The incline curriculum (TaskConfig::angle_curriculum_until): the largest incline a training
/// episode draws at the trainer's progress f ∈ [0, 1]. angle_max_rad when the curriculum is off.
[[nodiscard]] double curriculum_angle_max(const TaskConfig& task, double f);

/// The seed of an episode's observation noise: a hash of its start (goal, μ, first state), so the
/// same start sees the same noise and drawing it consumes nothing from the caller's generator
/// (runs without noise keep their random streams).
[[nodiscard]] std::uint64_t observation_seed(const EpisodeStart& start);

/// A benchmark episode's start as the twin flies it: run_benchmark_episode's draw for `seed`.
struct TaskEpisodeStart {
  physics::RigidBodyState s0;           ///< start state (hovering at rest)
  physics::DynamicsParams mu;           ///< dynamics of the episode
  double plate_angle_rad = 0.0;         ///< incline, rad
  Goal goal = Goal::Zero();             ///< g = [p_g, ṗ_g, z_g, ω_g]
  std::uint64_t max_physics_steps = 0;  ///< the benchmark's policy-step cap × N
  std::uint64_t observation_seed = 0;   ///< seed of μ's observation noise (observation_seed)
};
/// The start run_benchmark_episode draws for `seed` at `angle_rad` (< 0: from the task's range).
/// Throws std::logic_error if μ does not round-trip through DynamicsParams.
[[nodiscard]] TaskEpisodeStart benchmark_episode_start(const TaskConfig& task, double angle_rad, std::uint64_t seed);

// --- Termination -------------------------------------------------------------------------------

/// Inside the forbidden sphere (thesis §6.1.3 / Fig. 6.3): radius R, tangent under the landing point.
[[nodiscard]] bool in_forbidden_sphere(const TaskConfig& task, const physics::PlateFrame& plate,
                                       const Eigen::Vector3d& p_W);
/// A learning rollout stops after a physics step into this state: contact, the forbidden sphere,
/// or farther than out_of_bounds_m from the start.
[[nodiscard]] bool learning_terminal(const TaskConfig& task, const physics::PlateFrame& plate,
                                     const Eigen::Vector3d& p_W, const Eigen::Vector3d& p_start_W, bool in_contact);

/// The benchmark's "goal reached in flight" (design.md §8), fed one physics step at a time: the
/// sparse goal (the contract's tolerance) met at the end of a policy step (a step index that is a
/// multiple of N), before the first contact (camera contact or touchdown; latched).
class GoalInFlight {
 public:
  GoalInFlight() = default;
  GoalInFlight(const TaskConfig& task, const Goal& goal);
  /// After the physics step into `state`, the twin's step index `step_index` (≥ 1).
  void observe(std::uint64_t step_index, const physics::RigidBodyState& state, bool contact);
  [[nodiscard]] bool reached() const { return reached_; }

 private:
  bool contact_ = false;
  bool reached_ = false;
  std::uint64_t period_steps_ = 1;
  Goal goal_ = Goal::Zero();
  GoalTolerance tolerance_;
};

/// The perch commit (TaskConfig::commit_at_goal), for a twin stepped one physics step at a time:
/// the first time the goal is reached in flight (GoalInFlight), every later physics step gets the
/// idle command.
class PerchCommit {
 public:
  /// Inactive: never commits.
  PerchCommit() = default;
  /// Arms the commit for an episode towards `goal` (inactive if !task.commit_at_goal).
  PerchCommit(const TaskConfig& task, const Goal& goal, const physics::Airframe& airframe);

  /// After every physics step of the twin.
  void after_step(const physics::Twin& twin);
  [[nodiscard]] bool committed() const { return goal_.reached(); }
  /// It will cut the motors once the goal is reached (task.commit_at_goal).
  [[nodiscard]] bool armed() const { return active_; }
  /// Every rotor at its minimum speed: the command once committed.
  [[nodiscard]] const Eigen::VectorXd& idle_command() const { return idle_; }

 private:
  bool active_ = false;
  GoalInFlight goal_;
  Eigen::VectorXd idle_;
};

/// Where a learning rollout stops (LandingTask in learning mode under run_episode), fed one
/// physics step at a time: for a twin flying learning episodes for a DDS trainer, which ends each
/// where the trainer's rows end (twin/trainer/dds_episode_source.h) instead of flying on.
class LearningEnd {
 public:
  /// Inactive: never ends an episode.
  LearningEnd() = default;
  /// An episode from `p_start_W` towards `goal` on `plate`. `tolerance_scale`: the learning
  /// reward's curriculum scale (curriculum_tolerance_scale) the trainer judges with now; without
  /// it only terminal states end the episode, the goal does not.
  LearningEnd(const TaskConfig& task, const Goal& goal, const physics::PlateFrame& plate,
              const Eigen::Vector3d& p_start_W, std::optional<double> tolerance_scale);

  /// After the physics step into `state` (twin step index ≥ 1, any contact in that step). Returns
  /// why the learning episode ends at this state, "" while it goes on: "learning_terminal"
  /// (learning_terminal, or the goal box's failed end learning_goal_ends at a policy tick) or
  /// "learning_goal" (the learning reward at a policy tick). Latched: once ended, the same reason.
  std::string after_step(std::uint64_t step_index, const physics::RigidBodyState& state, bool in_contact);

 private:
  bool active_ = false;
  TaskConfig task_;
  Goal goal_ = Goal::Zero();
  physics::PlateFrame plate_;
  Eigen::Vector3d p_start_W_ = Eigen::Vector3d::Zero();
  std::optional<double> scale_;
  std::uint64_t period_steps_ = 1;
  std::string ended_;
};

/// Every rotor of `airframe` at its minimum speed (the perch commit's command).
[[nodiscard]] Eigen::VectorXd idle_command(const physics::Airframe& airframe);

}  // namespace perch::training
