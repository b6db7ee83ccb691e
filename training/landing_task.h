#pragma once
// The goal-conditioned landing task (design.md §5, thesis §6.1.3) on the physics twin and the
// geometric PD controller.
//
//   action      a ∈ [−1, 1]² → e_p = [x, s·a0, s·a1] (control/policy_action.h), held as a position
//               setpoint for the physics steps of one policy period (50 Hz over 2 ms by default)
//   goal        g = [p_g, ṗ_g = 0, z_g = plate normal, ω_g = 0]; p_g is the CoM when the feet rest
//               on the plate centre with z_B along the normal (from plate_frame and the airframe's feet)
//   observation s = [p − p_g (3), v_WB_W (3), z_B in W (3), y_B in W (3), w_WB_B (3), a_{t−1} (2),
//               t / episode_time (1)] = 18 values; the goal is a separate network input (td3.h).
//               The time since the episode start makes the time-limited task Markov (Pardo et
//               al. 2018, "Time limits in reinforcement learning") and lets the actor clone the
//               perching demonstrator, whose plan runs on the episode's clock
//   features    [p (3), v (3), q_WB (w, x, y, z) (4), ω (3), a_{t−1} (2), t (1)] = 16: the goal-free
//               state the observation is rebuilt from when HER relabels, and a demo state resets from
//   context     [plate angle (rad)]
//   start       hovering at rest at (0, 0, start_height) ± start_jitter per axis; pole at y = −2
//   terminal    (learning rollouts) the forbidden sphere of radius R tangent under the landing
//               point (centre p_P − R·n), any contact, 20 m from the start, a diverged step; a
//               state in contact never counts as a goal (goal_counts()), and an episode reset to
//               a mid-way state ends when its clock reaches episode_time (StepStatus::kTimeLimit)
//   benchmark   (Mode::kBenchmark) nothing but the twin's judge ends an episode: the policy flies
//               until the sparse goal is first reached in flight, then (TaskConfig::commit_at_goal)
//               the motors are cut to idle — the perch commit — or, without the commit, until the
//               first contact; the twin idles the motors after a feet-first touchdown, and the
//               judge decides landed / crashed / slid off / tipped over / timeout.
//   demos       TaskConfig::demonstrator: "perching" (control/perching_demonstrator.h, a planned
//               flare that reaches the whole goal) or "hover" (control/demonstrator.h, kDirect).

#include <atomic>
#include <memory>
#include <random>

#include "control/demonstrator.h"
#include "control/perching_demonstrator.h"
#include "control/geometric_controller.h"
#include "control/policy_action.h"
#include "physics/airframe.h"
#include "physics/dynamics_params.h"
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

/// The features of a state (LandingFeatures layout): what LandingTask::features() records, and what
/// a participant fed by DDS builds from a DroneState_ to get the same observation.
[[nodiscard]] Eigen::VectorXd landing_features(const physics::RigidBodyState& state, const Eigen::Vector2d& a_prev,
                                               double time_s);

class LandingTask final : public GoalEnv {
 public:
  enum class Mode { kLearning, kBenchmark };

  LandingTask(const TaskConfig& task, Mode mode);
  ~LandingTask() override;

  const GoalTaskSpec& spec() const override { return spec_; }
  int max_steps() const override { return max_steps_; }
  EpisodeStart sample_start(std::mt19937_64& rng, double angle_rad) override;
  void reset(const EpisodeStart& start) override;
  StepStatus step(const Eigen::VectorXd& action) override;
  Eigen::VectorXd demonstrator_action() override;
  Eigen::VectorXd features() const override;
  Eigen::VectorXd achieved_goal() const override;
  /// false after a learning step that touched anything (TaskConfig::reward_before_contact) and
  /// at a goal whose perch commit the judge did not call `landed` (TaskConfig::verify_landing).
  bool goal_counts() const override {
    return !(task_.reward_before_contact && contact_this_step_) && !commit_failed_;
  }
  /// Learning curricula: the tolerance scale (TaskConfig::tolerance_scale_final) and from when
  /// verify_landing applies. Never called in the benchmark, which keeps the contract.
  void set_progress(double f) override;
  /// The tolerances the learning reward judges now (the contract's × the curriculum's scale).
  [[nodiscard]] GoalTolerance learning_tolerance() const;

  /// The goal of an incline (p_g from the plate and the feet, z_g the plate normal, ṗ_g = ω_g = 0).
  [[nodiscard]] Goal goal_for_angle(double angle_rad) const;
  [[nodiscard]] const physics::Twin& twin() const { return *twin_; }
  [[nodiscard]] const Goal& goal() const { return goal_; }
  /// The camera was touched during the episode (in benchmark mode the episode goes on).
  [[nodiscard]] bool camera_touched() const { return camera_touched_; }
  /// Benchmark: the sparse goal was reached in flight and the motors were cut (commit_at_goal).
  [[nodiscard]] bool committed() const { return committed_; }

 private:
  [[nodiscard]] bool in_forbidden_sphere(const Eigen::Vector3d& p_W) const;
  [[nodiscard]] static control::DemonstratorParams direct_demonstrator_params() {
    control::DemonstratorParams p;
    p.kind = control::DemonstratorParams::Kind::kDirect;
    p.gain = 1.0;
    return p;
  }

  TaskConfig task_;
  Mode mode_;
  GoalTaskSpec spec_;
  physics::Airframe airframe_;
  control::GeometricControllerParams controller_params_;
  control::PolicyActionParams action_params_;
  std::unique_ptr<physics::Twin> twin_;
  std::unique_ptr<control::GeometricController> controller_;
  /// control's direct demonstrator, aimed each episode at a point above the goal (reset()).
  control::Demonstrator demonstrator_{direct_demonstrator_params()};
  /// The perching demonstrator (TaskConfig::demonstrator == "perching"), planned in reset().
  std::unique_ptr<control::PerchingDemonstrator> perching_;
  double feet_half_span_m_ = 0.0;  // largest |y| of a foot in B, m
  physics::RandomizationRanges ranges_;
  Eigen::VectorXd idle_command_;  // every rotor at its minimum speed (the perch commit)
  int physics_steps_per_action_ = 1;
  int max_steps_ = 1;
  double com_above_plate_m_ = 0.0;  // CoM height over the plate surface with the feet on it, m

  // Episode state.
  Goal goal_ = Goal::Zero();
  double angle_rad_ = 0.0;
  Eigen::Vector3d p_start_W_ = Eigen::Vector3d::Zero();
  Eigen::Vector2d a_prev_ = Eigen::Vector2d::Zero();
  bool camera_touched_ = false;
  bool committed_ = false;
  bool contact_this_step_ = false;  // the last learning step touched something
  // verify_landing: the goal was reached and its commit flown on; features() and achieved_goal()
  // report the goal state saved here, and commit_failed_ says the judge did not call it landed.
  // The curriculum's tolerance scale, shared with the reward of spec_ (and its copies).
  std::shared_ptr<std::atomic<double>> tolerance_scale_ = std::make_shared<std::atomic<double>>(1.0);
  double progress_ = 0.0;
  bool goal_state_frozen_ = false;
  bool commit_failed_ = false;
  Eigen::VectorXd frozen_features_, frozen_achieved_;
  // Flies the perch commit from the goal state until the judge decides; true if `landed`.
  [[nodiscard]] bool commit_lands();
  int steps_ = 0;  // policy steps since reset
};

/// Benchmark angles of design.md §8: {0, π/16, π/8, 3π/16, π/4, 5π/16, π/3}.
[[nodiscard]] std::vector<double> benchmark_angles();

}  // namespace perch::training
