#pragma once
// The goal-conditioned landing task (design.md §5, thesis §6.1.3) as a GoalEnv: the twin and the
// geometric PD controller in a control::ClosedLoop, run by the rules of training/landing_rules.h
// (ticks, goal, features, observation, start, learning-terminal test, perch commit), the same
// functions the DDS participants call.
//
//   action      a ∈ [−1, 1]² → e_p = [x, s·a0, s·a1] (control/policy_action.h), held as a position
//               setpoint for the physics steps of one policy period (50 Hz over 2 ms by default)
//   observation 18 values (landing_observation); the goal is a separate network input (td3.h).
//               The time since the episode start makes the time-limited task Markov (Pardo et
//               al. 2018, "Time limits in reinforcement learning") and lets the actor clone the
//               perching demonstrator, whose plan runs on the episode's clock
//   context     [plate angle (rad)]
//   learning    a state in contact never counts as a goal (goal_counts()), and an episode reset to
//               a mid-way state ends when its clock reaches episode_time (StepStatus::kTimeLimit)
//   benchmark   (Mode::kBenchmark) nothing but the twin's judge ends an episode: the policy flies
//               until the sparse goal is first reached in flight, then (TaskConfig::commit_at_goal)
//               the motors are cut to idle — the perch commit — or, without the commit, until the
//               first contact; the twin idles the motors after a feet-first touchdown, and the
//               judge decides landed / crashed / slid off / tipped over / timeout.
//   residual    (TaskConfig::residual) the action corrects the perching demonstrator's, whose
//               action in the seen state ends the features and the observation
//   demos       TaskConfig::demonstrator: "perching" (control/perching_demonstrator.h, a planned
//               flare that reaches the whole goal) or "hover" (control/demonstrator.h, kDirect).

#include <atomic>
#include <memory>
#include <random>

#include "control/closed_loop.h"
#include "control/demonstrator.h"
#include "control/geometric_controller.h"
#include "control/perching_demonstrator.h"
#include "control/policy_action.h"
#include "physics/airframe.h"
#include "physics/dynamics_params.h"
#include "physics/observation_model.h"
#include "physics/twin.h"
#include "training/goal_env.h"
#include "training/landing_goal.h"
#include "training/landing_rules.h"
#include "training/training_config.h"

namespace perch::training {

class LandingTask final : public GoalEnv {
 public:
  using Mode = TaskMode;

  LandingTask(const TaskConfig& task, Mode mode);
  ~LandingTask() override;

  const GoalTaskSpec& spec() const override { return spec_; }
  int max_steps() const override { return max_steps_; }
  EpisodeStart sample_start(std::mt19937_64& rng, double angle_rad) override;
  void reset(const EpisodeStart& start) override;
  StepStatus step(const Eigen::VectorXd& action) override;
  Eigen::VectorXd demonstrator_action() override;
  Eigen::VectorXd features() const override;
  /// The features of the state the policy observes: the truth through μ's observation channel
  /// (physics::ObservationModel: latency in physics steps, white noise), pushed every physics step.
  Eigen::VectorXd observed_features() const override;
  bool observation_is_truth() const override { return observation_.passes_truth(); }
  Eigen::VectorXd achieved_goal() const override;
  /// false after a learning step that touched anything (TaskConfig::reward_before_contact) and
  /// at a goal whose perch commit the judge did not call `landed` (TaskConfig::verify_landing).
  bool goal_counts() const override { return !(task_.reward_before_contact && contact_this_step_) && !commit_failed_; }
  /// Learning curricula: the tolerance scale (TaskConfig::tolerance_scale_final) and from when
  /// verify_landing applies. Never called in the benchmark, which keeps the contract.
  void set_progress(double f) override;
  /// The tolerances the learning reward judges now (the contract's × the curriculum's scale).
  [[nodiscard]] GoalTolerance learning_tolerance() const;

  /// The goal of an incline (landing_goal of the task's airframe).
  [[nodiscard]] Goal goal_for_angle(double angle_rad) const { return landing_goal(airframe_, angle_rad); }
  [[nodiscard]] const physics::Twin& twin() const { return loop_->twin(); }
  [[nodiscard]] const Goal& goal() const { return goal_; }
  /// The camera was touched during the episode (in benchmark mode the episode goes on).
  [[nodiscard]] bool camera_touched() const { return camera_touched_; }
  /// Benchmark: the sparse goal was reached in flight and the motors were cut (commit_at_goal).
  [[nodiscard]] bool committed() const { return commit_.committed(); }

 private:
  // Per physics step (ClosedLoop's hook): contact, the learning-terminal test, the perch commit.
  // Sets `terminal` when the episode ends there; false stops the policy step.
  bool after_physics_step(const physics::Twin& twin, physics::StepStatus status, bool& terminal);
  // What the policy sees now: the truth, or μ's observation of it.
  [[nodiscard]] const physics::RigidBodyState& seen_state() const {
    return observation_.observed(loop_->twin().state());
  }
  // Residual mode: the perching demonstrator's action in the state seen now (base_action_).
  void update_base_action();
  // The features of `state` at this tick (task_features: a_{t−1}, the clock, residual mode's a_demo).
  [[nodiscard]] Eigen::VectorXd features_of(const physics::RigidBodyState& state) const;
  // Flies the perch commit from the goal state until the judge decides; true if `landed`.
  [[nodiscard]] bool commit_lands();

  TaskConfig task_;
  Mode mode_;
  GoalTaskSpec spec_;
  physics::Airframe airframe_;
  control::PolicyActionParams action_params_;
  std::unique_ptr<control::ClosedLoop> loop_;  // the twin and the geometric controller
  /// control's direct demonstrator, aimed each episode at a point above the goal (reset()).
  control::Demonstrator demonstrator_;
  /// The perching demonstrator (TaskConfig::demonstrator == "perching"), planned in reset().
  std::unique_ptr<control::PerchingDemonstrator> perching_;
  double feet_half_span_m_ = 0.0;  // largest |y| of a foot in B, m
  Eigen::VectorXd idle_command_;   // every rotor at its minimum speed (verify_landing's commit)
  int max_steps_ = 1;

  // Episode state.
  Goal goal_ = Goal::Zero();
  double angle_rad_ = 0.0;
  Eigen::Vector3d p_start_W_ = Eigen::Vector3d::Zero();
  Eigen::Vector2d a_prev_ = Eigen::Vector2d::Zero();
  bool camera_touched_ = false;
  PerchCommit commit_;              // benchmark: the perch commit (landing_rules.h); inactive in learning
  bool contact_this_step_ = false;  // the last learning step touched something
  // The curriculum's tolerance scale, shared with the reward of spec_ (and its copies).
  std::shared_ptr<std::atomic<double>> tolerance_scale_ = std::make_shared<std::atomic<double>>(1.0);
  // Whether the commit-drop rule applies yet (TaskConfig::commit_drop_from), shared the same way.
  std::shared_ptr<std::atomic<bool>> drop_rule_on_;
  double progress_ = 0.0;
  // verify_landing: the goal was reached and its commit flown on; features() and achieved_goal()
  // report the goal state saved here, and commit_failed_ says the judge did not call it landed.
  bool goal_state_frozen_ = false;
  bool commit_failed_ = false;
  Eigen::VectorXd frozen_features_, frozen_achieved_;
  int steps_ = 0;  // policy steps since the episode start (a demo reset starts mid-way)
  // μ's observation channel: what the policy (and the demonstrator in its seat) sees, its noise
  // seeded per episode from the start (observation_seed).
  physics::ObservationChannel observation_;
  Eigen::Vector2d base_action_ = Eigen::Vector2d::Zero();  // residual mode: a_demo at this tick
};

/// Benchmark angles of design.md §8: {0, π/16, π/8, 3π/16, π/4, 5π/16, π/3}.
[[nodiscard]] std::vector<double> benchmark_angles();

}  // namespace perch::training
