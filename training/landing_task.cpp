#include "training/landing_task.h"

#include <algorithm>
#include <cmath>

namespace perch::training {
namespace {

physics::RigidBodyState state_from_features(const Eigen::Ref<const Eigen::VectorXd>& f) {
  physics::RigidBodyState s;
  s.p_WB_W = f.segment<3>(LandingFeatures::kPosition);
  s.v_WB_W = f.segment<3>(LandingFeatures::kVelocity);
  s.q_WB = Eigen::Quaterniond(f[LandingFeatures::kQuaternion], f[LandingFeatures::kQuaternion + 1],
                              f[LandingFeatures::kQuaternion + 2], f[LandingFeatures::kQuaternion + 3])
               .normalized();
  s.w_WB_B = f.segment<3>(LandingFeatures::kAngularVelocity);
  return s;
}

// The curriculum tightens position and velocity, the two that set how hard the perch commit
// drops the drone; tilt and rate keep the contract's.
GoalTolerance scaled_tolerance(GoalTolerance t, double scale) {
  t.position_m *= scale;
  t.velocity_mps *= scale;
  return t;
}

}  // namespace

GoalTolerance LandingTask::learning_tolerance() const { return scaled_tolerance(task_.tolerance, tolerance_scale_->load()); }

void LandingTask::set_progress(double f) {
  progress_ = std::clamp(f, 0.0, 1.0);
  tolerance_scale_->store(1.0 + progress_ * (task_.tolerance_scale_final - 1.0));
}

std::vector<double> benchmark_angles() {
  return {0.0, M_PI / 16.0, M_PI / 8.0, 3.0 * M_PI / 16.0, M_PI / 4.0, 5.0 * M_PI / 16.0, M_PI / 3.0};
}

LandingTask::LandingTask(const TaskConfig& task, Mode mode)
    : task_(task),
      mode_(mode),
      airframe_(physics::load_airframe_by_name(task.airframe)),
      controller_params_(control::load_controller_params_by_name(task.airframe)),
      ranges_(task.randomize_dynamics ? physics::RandomizationRanges{} : physics::RandomizationRanges::none()) {
  // The learning action needs tilts up to the steepest benchmark plate (π/3): the shipped gains'
  // 0.6 rad limit is for ordinary flight, so the task sets its own (TaskConfig::max_tilt_rad).
  controller_params_.max_tilt_rad = task.max_tilt_rad;
  controller_params_.validate("landing task controller");
  action_params_.scale_m = task.action_scale_m;
  control::validate(action_params_);
  demonstrator_ = control::Demonstrator(direct_demonstrator_params(), action_params_);
  if (task.demonstrator == "perching") {
    control::PerchingDemonstratorParams demo;
    demo.duration_s = task.demo_duration_s;
    demo.braking_thrust_ratio = task.demo_braking_thrust_ratio;
    demo.lead_s = task.demo_lead_s;
    demo.position_gain = task.demo_position_gain;
    demo.velocity_gain = task.demo_velocity_gain;
    perching_ = std::make_unique<control::PerchingDemonstrator>(demo, controller_params_, airframe_.mass_kg,
                                                                action_params_);
  }
  for (const physics::FootSpec& foot : airframe_.feet) {
    feet_half_span_m_ = std::max(feet_half_span_m_, std::abs(foot.p_BF_B.y()));
  }
  physics_steps_per_action_ = physics_steps_per_action(task);
  max_steps_ = std::max(1, static_cast<int>(std::lround(task.episode_time_s * task.policy_rate_hz)));
  physics::TwinOptions options;
  options.dt_s = task.physics_dt_s;
  options.judge.out_of_bounds_m = task.out_of_bounds_m;
  options.time_limit_s = task.episode_time_s + task.run_on_s;
  options.motor_idle_after_touchdown = true;
  if (mode == Mode::kBenchmark) {
    // The benchmark flies the policy to the first contact and then lets the judge watch the rest.
    max_steps_ += static_cast<int>(std::lround(task.run_on_s * task.policy_rate_hz));
  }
  twin_ = std::make_unique<physics::Twin>(airframe_, physics::SceneParams{}, options);
  idle_command_ = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(airframe_.rotors.size()),
                                            airframe_.rotor_speed_min_radps);
  controller_ = std::make_unique<control::GeometricController>(airframe_, controller_params_);
  // CoM above the plate surface when the feet rest on it with z_B along the normal.
  double lowest = 0.0;
  for (const physics::FootSpec& foot : airframe_.feet) lowest = std::min(lowest, foot.p_BF_B.z() - foot.radius_m);
  com_above_plate_m_ = -lowest;

  spec_.feature_dim = LandingFeatures::kDim;
  spec_.goal_dim = GoalLayout::kDim;
  spec_.obs_dim = kLandingObsDim;
  spec_.action_dim = 2;
  spec_.privileged_dim = static_cast<int>(physics::DynamicsParams::names().size());
  const GoalTolerance tolerance = task.tolerance;
  spec_.reward = [tolerance, scale = tolerance_scale_](const Eigen::Ref<const Eigen::VectorXd>& achieved,
                                                     const Eigen::Ref<const Eigen::VectorXd>& desired) {
    return sparse_reward(achieved, desired, scaled_tolerance(tolerance, scale->load()));
  };
  const double episode_time_s = task.episode_time_s;
  spec_.observe = [episode_time_s](const Eigen::Ref<const Eigen::VectorXd>& f, const Eigen::Ref<const Eigen::VectorXd>& g,
                                   Eigen::Ref<Eigen::VectorXd> obs) {
    const physics::RigidBodyState s = state_from_features(f);
    const Eigen::Matrix3d R_WB = s.q_WB.toRotationMatrix();
    obs.segment<3>(0) = s.p_WB_W - g.segment<3>(GoalLayout::kPosition);
    obs.segment<3>(3) = s.v_WB_W;
    obs.segment<3>(6) = R_WB.col(2);
    obs.segment<3>(9) = R_WB.col(1);
    obs.segment<3>(12) = s.w_WB_B;
    obs.segment<2>(15) = f.segment<2>(LandingFeatures::kPrevAction);
    obs[17] = f[LandingFeatures::kTime] / episode_time_s;
  };
  spec_.goal_is_terminal = true;
}

LandingTask::~LandingTask() = default;

Goal LandingTask::goal_for_angle(double angle_rad) const {
  physics::SceneParams scene = twin_->scene();
  scene.plate_angle_rad = angle_rad;
  const physics::PlateFrame plate = physics::plate_frame(scene);
  Goal g = Goal::Zero();
  g.segment<3>(GoalLayout::kPosition) = plate.p_WP_W + com_above_plate_m_ * plate.normal_W();
  g.segment<3>(GoalLayout::kZAxis) = plate.normal_W();
  return g;
}

EpisodeStart LandingTask::sample_start(std::mt19937_64& rng, double angle_rad) {
  EpisodeStart start;
  const double angle =
      angle_rad >= 0.0 ? angle_rad : std::uniform_real_distribution<double>(task_.angle_min_rad, task_.angle_max_rad)(rng);
  std::uniform_real_distribution<double> jitter(-task_.start_jitter_m, task_.start_jitter_m);
  const Eigen::Vector3d p0(jitter(rng), jitter(rng), task_.start_height_m + jitter(rng));
  const physics::DynamicsParams mu = physics::draw_dynamics(ranges_, rng);
  start.context = Eigen::VectorXd::Constant(1, angle);
  const std::vector<double> mu_vec = mu.to_vector();
  start.privileged = Eigen::Map<const Eigen::VectorXd>(mu_vec.data(), static_cast<Eigen::Index>(mu_vec.size()));
  start.goal = goal_for_angle(angle);
  start.features = Eigen::VectorXd::Zero(LandingFeatures::kDim);
  start.features.segment<3>(LandingFeatures::kPosition) = p0;
  start.features[LandingFeatures::kQuaternion] = 1.0;  // level, at rest
  return start;
}

void LandingTask::reset(const EpisodeStart& start) {
  angle_rad_ = start.context[0];
  twin_->set_plate_angle(angle_rad_);
  physics::DynamicsParams mu;
  if (start.privileged.size() == static_cast<Eigen::Index>(physics::DynamicsParams::names().size())) {
    mu = physics::DynamicsParams::from_vector(start.privileged);
  }
  const physics::RigidBodyState s0 = state_from_features(start.features);
  twin_->reset(s0, mu);
  controller_->reset();
  goal_ = start.goal;
  p_start_W_ = s0.p_WB_W;
  a_prev_ = start.features.segment<2>(LandingFeatures::kPrevAction);
  camera_touched_ = false;
  committed_ = false;
  contact_this_step_ = false;
  goal_state_frozen_ = false;
  commit_failed_ = false;
  steps_ = static_cast<int>(std::lround(start.features[LandingFeatures::kTime] * task_.policy_rate_hz));
  if (perching_) {
    perching_->reset(s0.p_WB_W, goal_.segment<3>(GoalLayout::kPosition), goal_.segment<3>(GoalLayout::kZAxis));
  }
  // The hover demonstrator's target: above the goal, high enough that level feet clear the inclined
  // plate. A direct demonstrator draws nothing from the generator.
  std::mt19937_64 no_draws;
  demonstrator_.reset(goal_.segment<3>(GoalLayout::kPosition) +
                          Eigen::Vector3d(0, 0, task_.demo_hover_above_m + feet_half_span_m_ * std::tan(angle_rad_)),
                      no_draws);
}

bool LandingTask::in_forbidden_sphere(const Eigen::Vector3d& p_W) const {
  // thesis §6.1.3 / Fig. 6.3: a sphere of radius R under the landing point, tangent to it.
  const physics::PlateFrame plate = twin_->plate();
  const Eigen::Vector3d centre = plate.p_WP_W - task_.forbidden_radius_m * plate.normal_W();
  return (p_W - centre).norm() < task_.forbidden_radius_m;
}

StepStatus LandingTask::step(const Eigen::VectorXd& action) {
  const Eigen::Vector2d a = control::clip_action(Eigen::Vector2d(action[0], action[1]));
  a_prev_ = a;
  // §6.1.3: the action becomes a position setpoint at the policy tick, held until the next one.
  const control::PositionSetpoint setpoint = control::action_to_setpoint(a, twin_->state(), action_params_);
  const double dt = twin_->options().dt_s;
  ++steps_;
  contact_this_step_ = false;
  for (int k = 0; k < physics_steps_per_action_; ++k) {
    const control::ControlOutput out = controller_->update(twin_->state(), setpoint, dt);
    // After the perch commit the motors are cut: the drone drops onto the plate.
    const physics::StepStatus status = committed_ ? twin_->step(idle_command_) : twin_->step(out.rotor_speed_radps);
    if (status == physics::StepStatus::kDiverged || status == physics::StepStatus::kRejectedCommand) {
      return StepStatus::kTerminal;
    }
    camera_touched_ = camera_touched_ || twin_->camera_contact();
    if (mode_ == Mode::kBenchmark) {
      if (status == physics::StepStatus::kEnded) return StepStatus::kTerminal;
      continue;
    }
    // Learning rollouts end at any contact, in the forbidden sphere and out of bounds. A state
    // in contact does not count as a goal (goal_counts()): the benchmark judges it before contact.
    const Eigen::Vector3d& p = twin_->state().p_WB_W;
    contact_this_step_ = contact_this_step_ || twin_->contacts().any();
    if (contact_this_step_ || status == physics::StepStatus::kEnded || in_forbidden_sphere(p) ||
        (p - p_start_W_).norm() > task_.out_of_bounds_m) {
      return StepStatus::kTerminal;
    }
  }
  // The goal reached in flight: with verify_landing, it counts only if the perch commit lands.
  if (mode_ == Mode::kLearning && task_.verify_landing && progress_ >= task_.verify_landing_from &&
      sparse_reward(achieved_goal(), goal_, learning_tolerance()) > 0.5) {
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
  // The perch commit (benchmark): the goal is checked once per policy step, as the benchmark does.
  if (mode_ == Mode::kBenchmark && task_.commit_at_goal && !committed_ && !camera_touched_ &&
      !twin_->judge().touched_down && sparse_reward(achieved_goal(), goal_, task_.tolerance) > 0.5) {
    committed_ = true;
  }
  return StepStatus::kRunning;
}

bool LandingTask::commit_lands() {
  const int steps = std::max(1, static_cast<int>(std::lround(task_.verify_landing_s / twin_->options().dt_s)));
  for (int k = 0; k < steps; ++k) {
    const physics::StepStatus status = twin_->step(idle_command_);
    if (status == physics::StepStatus::kEnded) break;
    if (status == physics::StepStatus::kDiverged || status == physics::StepStatus::kRejectedCommand) return false;
  }
  return twin_->judge().outcome == physics::Outcome::kLanded;
}

Eigen::VectorXd LandingTask::demonstrator_action() {
  if (perching_) {
    // The planned flare (control/perching_demonstrator.h), at the time of this policy step.
    return Eigen::VectorXd(perching_->act(twin_->state(), steps_ / task_.policy_rate_hz));
  }
  // A stable, non-optimized demonstrator (design.md §4, control/demonstrator.h): steer the position
  // error toward the point above the goal set in reset(), ignoring the tilt, velocity and rate
  // goals. At angle 0 it reaches the goal; elsewhere it hovers near it. A gentle one: at most half
  // the action range.
  const Eigen::Vector2d a = demonstrator_.act(twin_->state()).cwiseMax(-0.5).cwiseMin(0.5);
  return Eigen::VectorXd(a);
}

Eigen::VectorXd landing_features(const physics::RigidBodyState& s, const Eigen::Vector2d& a_prev, double time_s) {
  Eigen::VectorXd f(LandingFeatures::kDim);
  f.segment<3>(LandingFeatures::kPosition) = s.p_WB_W;
  f.segment<3>(LandingFeatures::kVelocity) = s.v_WB_W;
  f[LandingFeatures::kQuaternion] = s.q_WB.w();
  f[LandingFeatures::kQuaternion + 1] = s.q_WB.x();
  f[LandingFeatures::kQuaternion + 2] = s.q_WB.y();
  f[LandingFeatures::kQuaternion + 3] = s.q_WB.z();
  f.segment<3>(LandingFeatures::kAngularVelocity) = s.w_WB_B;
  f.segment<2>(LandingFeatures::kPrevAction) = a_prev;
  f[LandingFeatures::kTime] = time_s;
  return f;
}

Eigen::VectorXd LandingTask::features() const {
  if (goal_state_frozen_) return frozen_features_;
  return landing_features(twin_->state(), a_prev_, steps_ / task_.policy_rate_hz);
}

Eigen::VectorXd LandingTask::achieved_goal() const {
  if (goal_state_frozen_) return frozen_achieved_;
  return training::achieved_goal(twin_->state());
}

}  // namespace perch::training
