#include "training/landing_task.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace perch::training {
namespace {

// The hover demonstrator: control's direct one, steering the position error only.
control::DemonstratorParams direct_demonstrator_params() {
  control::DemonstratorParams p;
  p.kind = control::DemonstratorParams::Kind::kDirect;
  p.gain = 1.0;
  return p;
}

}  // namespace

GoalTolerance LandingTask::learning_tolerance() const {
  return learning_goal_tolerance(task_, tolerance_scale_->load());
}

void LandingTask::set_progress(double f) {
  progress_ = std::clamp(f, 0.0, 1.0);
  tolerance_scale_->store(curriculum_tolerance_scale(task_, progress_));
  drop_rule_on_->store(progress_ >= task_.commit_drop_from);
}

std::vector<double> benchmark_angles() {
  return {0.0, M_PI / 16.0, M_PI / 8.0, 3.0 * M_PI / 16.0, M_PI / 4.0, 5.0 * M_PI / 16.0, M_PI / 3.0};
}

LandingTask::LandingTask(const TaskConfig& task, Mode mode)
    : task_(task),
      mode_(mode),
      airframe_(physics::load_airframe_by_name(task.airframe)),
      action_params_(task_action_params(task)),
      demonstrator_(direct_demonstrator_params(), action_params_),
      idle_command_(idle_command(airframe_)),
      max_steps_(max_policy_steps(task, mode)),
      drop_rule_on_(std::make_shared<std::atomic<bool>>(task.commit_drop_from <= 0.0)) {
  control::GeometricControllerParams gains = task_controller_params(task);
  if (task.residual && task.demonstrator != "perching") {
    throw std::invalid_argument("landing task: task.residual needs demonstrator = \"perching\", got \"" +
                                task.demonstrator + "\"");
  }
  if (task.demonstrator == "perching") {
    perching_ = std::make_unique<control::PerchingDemonstrator>(task_perching_demonstrator(task, airframe_));
  }
  for (const physics::FootSpec& foot : airframe_.feet) {
    feet_half_span_m_ = std::max(feet_half_span_m_, std::abs(foot.p_BF_B.y()));
  }
  control::ClosedLoopOptions loop;
  loop.physics_steps_per_policy_step = physics_steps_per_action(task);
  loop.action = action_params_;
  if (task.controller == "px4") loop.px4_controller = task_px4_controller_params(task);
  loop_ =
      std::make_unique<control::ClosedLoop>(airframe_, physics::SceneParams{}, gains, loop, task_twin_options(task));

  spec_.feature_dim = landing_feature_dim(task);
  spec_.goal_dim = GoalLayout::kDim;
  spec_.obs_dim = landing_obs_dim(task);
  spec_.action_dim = 2;
  spec_.privileged_dim = static_cast<int>(physics::DynamicsParams::names().size());
  // The benchmark's reward is the contract's: no curriculum (its scale stays 1), no drop rule.
  TaskConfig rule = task;
  if (mode == Mode::kBenchmark) rule.commit_drop_speed_mps = 0.0;
  TaskConfig no_drop = rule;
  no_drop.commit_drop_speed_mps = 0.0;
  spec_.reward = [rule, no_drop, scale = tolerance_scale_, on = drop_rule_on_](
                     const Eigen::Ref<const Eigen::VectorXd>& achieved,
                     const Eigen::Ref<const Eigen::VectorXd>& desired) {
    return learning_reward(on->load() ? rule : no_drop, achieved, desired, scale->load());
  };
  spec_.observe = [task](const Eigen::Ref<const Eigen::VectorXd>& f, const Eigen::Ref<const Eigen::VectorXd>& g,
                         Eigen::Ref<Eigen::VectorXd> obs) { task_observation(task, f, g, obs); };
  spec_.goal_is_terminal = true;
  if (mode == Mode::kLearning && task.commit_drop_speed_mps > 0.0) {
    spec_.ends = [task, on = drop_rule_on_](const Eigen::Ref<const Eigen::VectorXd>& achieved,
                                            const Eigen::Ref<const Eigen::VectorXd>& desired) {
      return on->load() && learning_goal_ends(task, achieved, desired);
    };
  }
}

LandingTask::~LandingTask() = default;

EpisodeStart LandingTask::sample_start(std::mt19937_64& rng, double angle_rad) {
  return sample_landing_start(task_, airframe_, rng, angle_rad);
}

void LandingTask::reset(const EpisodeStart& start) {
  angle_rad_ = start.context[0];
  loop_->twin().set_plate_angle(angle_rad_);
  physics::DynamicsParams mu;
  if (start.privileged.size() == static_cast<Eigen::Index>(physics::DynamicsParams::names().size())) {
    mu = physics::DynamicsParams::from_vector(start.privileged);
  }
  const physics::RigidBodyState s0 = state_from_features(start.features);
  loop_->reset(s0, mu);
  observation_.reset(mu, loop_->twin().state(), observation_seed(start));
  goal_ = start.goal;
  p_start_W_ = s0.p_WB_W;
  a_prev_ = start.features.segment<2>(LandingFeatures::kPrevAction);
  camera_touched_ = false;
  commit_ = mode_ == Mode::kBenchmark ? PerchCommit(task_, goal_, airframe_) : PerchCommit();
  contact_this_step_ = false;
  goal_state_frozen_ = false;
  commit_failed_ = false;
  steps_ = static_cast<int>(std::lround(start.features[LandingFeatures::kTime] * task_.policy_rate_hz));
  if (perching_) {
    perching_->reset(s0.p_WB_W, goal_.segment<3>(GoalLayout::kPosition), goal_.segment<3>(GoalLayout::kZAxis));
  }
  update_base_action();
  // The hover demonstrator's target: above the goal, high enough that level feet clear the inclined
  // plate. A direct demonstrator draws nothing from the generator.
  std::mt19937_64 no_draws;
  demonstrator_.reset(goal_.segment<3>(GoalLayout::kPosition) +
                          Eigen::Vector3d(0, 0, task_.demo_hover_above_m + feet_half_span_m_ * std::tan(angle_rad_)),
                      no_draws);
}

bool LandingTask::after_physics_step(const physics::Twin& twin, physics::StepStatus status, bool& terminal) {
  camera_touched_ = camera_touched_ || twin.camera_contact();
  observation_.push(twin.state());
  if (mode_ == Mode::kBenchmark) {
    // Nothing but the twin's judge ends a benchmark episode; the perch commit cuts the motors.
    if (status == physics::StepStatus::kEnded) {
      terminal = true;
      return false;
    }
    commit_.after_step(twin);
    return true;
  }
  // A state in contact does not count as a goal (goal_counts()): the benchmark judges it before contact.
  contact_this_step_ = contact_this_step_ || twin.contacts().any();
  if (status == physics::StepStatus::kEnded ||
      learning_terminal(task_, twin.plate(), twin.state().p_WB_W, p_start_W_, contact_this_step_)) {
    terminal = true;
    return false;
  }
  return true;
}

void LandingTask::update_base_action() {
  if (task_.residual) base_action_ = perching_->act(seen_state(), steps_ / task_.policy_rate_hz);
}

StepStatus LandingTask::step(const Eigen::VectorXd& action) {
  // Residual mode: the policy's action corrects the perching demonstrator's, fixed at this tick.
  const Eigen::Vector2d a_policy(action[0], action[1]);
  const Eigen::Vector2d a =
      task_.residual ? residual_action(base_action_, a_policy, task_.residual_scale) : control::clip_action(a_policy);
  a_prev_ = a;
  ++steps_;
  contact_this_step_ = false;
  // §6.1.3: the action becomes a position setpoint at the policy tick, held until the next one;
  // after the perch commit the motors are cut and the drone drops onto the plate.
  loop_->set_motors_idle(commit_.committed());
  bool terminal = false;
  // The setpoint's position form is taken at the state the policy sees (as the policy participant
  // forms it from observed_state); the controller flies it on the truth.
  const control::PositionSetpoint setpoint = control::action_to_setpoint(a, seen_state(), action_params_);
  const control::PolicyStepRecord r = loop_->step(setpoint, [&](const physics::Twin& twin, physics::StepStatus status) {
    return after_physics_step(twin, status, terminal);
  });
  update_base_action();
  if (terminal || r.step_status == physics::StepStatus::kDiverged ||
      r.step_status == physics::StepStatus::kRejectedCommand) {
    return StepStatus::kTerminal;
  }
  // The goal reached in flight (the spec's learning reward, its curricula included): with
  // verify_landing, it counts only if the perch commit lands.
  if (mode_ == Mode::kLearning && task_.verify_landing && progress_ >= task_.verify_landing_from &&
      spec_.reward(achieved_goal(), goal_) > 0.5) {
    frozen_features_ = features();
    frozen_achieved_ = achieved_goal();
    goal_state_frozen_ = true;
    commit_failed_ = !commit_lands();
    // A landing ends the episode as a reached goal (goal_is_terminal); a crash is a terminal state.
    return commit_failed_ ? StepStatus::kTerminal : StepStatus::kRunning;
  }
  // An episode reset to a state mid-way (a demo reset) ends when its clock reaches the time
  // limit, so the clock feature t / episode_time never leaves the [0, 1] a fresh start trains on.
  if (mode_ == Mode::kLearning && task_.clock_in_range && steps_ >= max_steps_) return StepStatus::kTimeLimit;
  return StepStatus::kRunning;
}

bool LandingTask::commit_lands() {
  physics::Twin& twin = loop_->twin();
  const int steps = std::max(1, static_cast<int>(std::lround(task_.verify_landing_s / twin.options().dt_s)));
  for (int k = 0; k < steps; ++k) {
    const physics::StepStatus status = twin.step(idle_command_);
    if (status == physics::StepStatus::kEnded) break;
    if (status == physics::StepStatus::kDiverged || status == physics::StepStatus::kRejectedCommand) return false;
  }
  return twin.judge().outcome == physics::Outcome::kLanded;
}

Eigen::VectorXd LandingTask::demonstrator_action() {
  // Residual mode: the demonstrator's own action is no correction.
  if (task_.residual) return Eigen::VectorXd::Zero(2);
  // The demonstrator sits in the policy's seat: it sees what the policy would (μ's observation channel).
  const physics::RigidBodyState& s = seen_state();
  if (perching_) {
    // The planned flare (control/perching_demonstrator.h), at the time of this policy step.
    return Eigen::VectorXd(perching_->act(s, steps_ / task_.policy_rate_hz));
  }
  // A stable, non-optimized demonstrator (design.md §4, control/demonstrator.h): steer the position
  // error toward the point above the goal set in reset(), ignoring the tilt, velocity and rate
  // goals. At angle 0 it reaches the goal; elsewhere it hovers near it. A gentle one: at most half
  // the action range.
  const Eigen::Vector2d a = demonstrator_.act(s).cwiseMax(-0.5).cwiseMin(0.5);
  return Eigen::VectorXd(a);
}

Eigen::VectorXd LandingTask::features_of(const physics::RigidBodyState& state) const {
  return task_features(task_, state, a_prev_, episode_clock_s(task_, static_cast<std::uint64_t>(steps_)), base_action_);
}

Eigen::VectorXd LandingTask::features() const {
  if (goal_state_frozen_) return frozen_features_;
  return features_of(loop_->twin().state());
}

Eigen::VectorXd LandingTask::observed_features() const {
  if (goal_state_frozen_ || observation_.passes_truth()) return features();
  return features_of(seen_state());
}

Eigen::VectorXd LandingTask::achieved_goal() const {
  if (goal_state_frozen_) return frozen_achieved_;
  return training::achieved_goal(loop_->twin().state());
}

}  // namespace perch::training
