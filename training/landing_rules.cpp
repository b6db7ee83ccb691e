#include "training/landing_rules.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace perch::training {
namespace {

// FNV-1a over the bytes of a vector's values.
std::uint64_t hash_values(const Eigen::VectorXd& v, std::uint64_t h) {
  const auto* bytes = reinterpret_cast<const unsigned char*>(v.data());
  for (std::size_t i = 0; i < static_cast<std::size_t>(v.size()) * sizeof(double); ++i) {
    h = (h ^ bytes[i]) * 1099511628211ULL;
  }
  return h;
}

}  // namespace

int physics_steps_per_action(const TaskConfig& task) {
  return std::max(1, static_cast<int>(std::lround(1.0 / (task.policy_rate_hz * task.physics_dt_s))));
}

int max_policy_steps(const TaskConfig& task, TaskMode mode) {
  int steps = std::max(1, static_cast<int>(std::lround(task.episode_time_s * task.policy_rate_hz)));
  // The benchmark flies the policy to the first contact and then lets the judge watch the rest.
  if (mode == TaskMode::kBenchmark) steps += static_cast<int>(std::lround(task.run_on_s * task.policy_rate_hz));
  return steps;
}

physics::TwinOptions task_twin_options(const TaskConfig& task) {
  physics::TwinOptions options;
  options.dt_s = task.physics_dt_s;
  options.judge.out_of_bounds_m = task.out_of_bounds_m;
  options.time_limit_s = task.episode_time_s + task.run_on_s;
  options.motor_idle_after_touchdown = true;
  return options;
}

control::GeometricControllerParams task_controller_params(const TaskConfig& task) {
  control::GeometricControllerParams gains = control::load_controller_params_by_name(task.airframe);
  gains.max_tilt_rad = task.max_tilt_rad;
  gains.validate("landing task controller");
  return gains;
}

control::Px4ControllerParams task_px4_controller_params(const TaskConfig& task) {
  control::Px4ControllerParams p;
  p.tilt_max_rad = task.max_tilt_rad;  // MPC_TILTMAX_AIR: a perching vehicle needs more than 45°
  p.validate();
  return p;
}

control::PolicyActionParams task_action_params(const TaskConfig& task) {
  control::PolicyActionParams p;
  p.scale_m = task.action_scale_m;
  control::validate(p);
  return p;
}

double episode_clock_s(const TaskConfig& task, std::uint64_t policy_steps) {
  return static_cast<double>(policy_steps) / task.policy_rate_hz;
}

Goal landing_goal(const physics::Airframe& airframe, double angle_rad) {
  physics::SceneParams scene;
  scene.plate_angle_rad = angle_rad;
  const physics::PlateFrame plate = physics::plate_frame(scene);
  Goal g = Goal::Zero();
  g.segment<3>(GoalLayout::kPosition) = physics::landing_point_W(airframe, plate);
  g.segment<3>(GoalLayout::kZAxis) = plate.normal_W();
  return g;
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

void landing_observation(const Eigen::Ref<const Eigen::VectorXd>& f, const Eigen::Ref<const Eigen::VectorXd>& g,
                         double episode_time_s, Eigen::Ref<Eigen::VectorXd> obs) {
  const physics::RigidBodyState s = state_from_features(f);
  const Eigen::Matrix3d R_WB = s.q_WB.toRotationMatrix();
  obs.segment<3>(0) = s.p_WB_W - g.segment<3>(GoalLayout::kPosition);
  obs.segment<3>(3) = s.v_WB_W;
  obs.segment<3>(6) = R_WB.col(2);
  obs.segment<3>(9) = R_WB.col(1);
  obs.segment<3>(12) = s.w_WB_B;
  obs.segment<2>(15) = f.segment<2>(LandingFeatures::kPrevAction);
  obs[17] = f[LandingFeatures::kTime] / episode_time_s;
}

int landing_feature_dim(const TaskConfig& task) { return task.residual ? kResidualFeatureDim : LandingFeatures::kDim; }

int landing_obs_dim(const TaskConfig& task) { return task.residual ? kResidualObsDim : kLandingObsDim; }

Eigen::VectorXd task_features(const TaskConfig& task, const physics::RigidBodyState& state,
                              const Eigen::Vector2d& a_prev, double time_s, const Eigen::Vector2d& a_demo) {
  Eigen::VectorXd f = landing_features(state, a_prev, time_s);
  if (!task.residual) return f;
  f.conservativeResize(kResidualFeatureDim);
  f.tail<2>() = a_demo;
  return f;
}

void task_observation(const TaskConfig& task, const Eigen::Ref<const Eigen::VectorXd>& f,
                      const Eigen::Ref<const Eigen::VectorXd>& g, Eigen::Ref<Eigen::VectorXd> obs) {
  landing_observation(f.head<LandingFeatures::kDim>(), g, task.episode_time_s, obs.head<kLandingObsDim>());
  if (task.residual) obs.tail<2>() = f.tail<2>();
}

control::PerchingDemonstrator task_perching_demonstrator(const TaskConfig& task, const physics::Airframe& airframe) {
  if (task.controller == "px4") {
    return control::PerchingDemonstrator(task.perching, task_px4_controller_params(task), airframe.mass_kg,
                                         task_action_params(task));
  }
  return control::PerchingDemonstrator(task.perching, task_controller_params(task), airframe.mass_kg,
                                       task_action_params(task));
}

Eigen::Vector2d residual_action(const Eigen::Vector2d& a_demo, const Eigen::Vector2d& a_policy, double scale) {
  return control::clip_action(a_demo + scale * control::clip_action(a_policy));
}

double curriculum_angle_max(const TaskConfig& task, double f) {
  if (task.angle_curriculum_until <= 0.0) return task.angle_max_rad;
  const double w = std::clamp(f / task.angle_curriculum_until, 0.0, 1.0);
  return task.angle_curriculum_start_rad + w * (task.angle_max_rad - task.angle_curriculum_start_rad);
}

EpisodeStart sample_landing_start(const TaskConfig& task, const physics::Airframe& airframe, std::mt19937_64& rng,
                                  double angle_rad) {
  EpisodeStart start;
  const double angle = angle_rad >= 0.0
                           ? angle_rad
                           : std::uniform_real_distribution<double>(task.angle_min_rad, task.angle_max_rad)(rng);
  std::uniform_real_distribution<double> jitter(-task.start_jitter_m, task.start_jitter_m);
  const Eigen::Vector3d p0(jitter(rng), jitter(rng), task.start_height_m + jitter(rng));
  const physics::RandomizationRanges ranges =
      task.randomize_dynamics ? physics::RandomizationRanges{} : physics::RandomizationRanges::none();
  const physics::DynamicsParams mu = physics::draw_dynamics(ranges, rng);
  start.context = Eigen::VectorXd::Constant(1, angle);
  const std::vector<double> mu_vec = mu.to_vector();
  start.privileged = Eigen::Map<const Eigen::VectorXd>(mu_vec.data(), static_cast<Eigen::Index>(mu_vec.size()));
  start.goal = landing_goal(airframe, angle);
  start.features = Eigen::VectorXd::Zero(landing_feature_dim(task));
  start.features.segment<3>(LandingFeatures::kPosition) = p0;
  start.features[LandingFeatures::kQuaternion] = 1.0;  // level, at rest
  return start;
}

std::uint64_t observation_seed(const EpisodeStart& start) {
  std::uint64_t h = 14695981039346656037ULL;
  for (const Eigen::VectorXd* v : {&start.context, &start.privileged, &start.goal, &start.features}) {
    h = hash_values(*v, h);
  }
  return h;
}

TaskEpisodeStart benchmark_episode_start(const TaskConfig& task, double angle_rad, std::uint64_t seed) {
  std::mt19937_64 rng(seed);  // as run_benchmark_episode
  const EpisodeStart start = sample_landing_start(task, physics::load_airframe_by_name(task.airframe), rng, angle_rad);
  TaskEpisodeStart out;
  out.s0 = state_from_features(start.features);
  const std::vector<std::string> names = physics::DynamicsParams::names();
  if (start.privileged.size() != static_cast<Eigen::Index>(names.size())) {
    throw std::logic_error("landing task start: μ has " + std::to_string(start.privileged.size()) +
                           " values, expected " + std::to_string(names.size()));
  }
  out.mu = physics::DynamicsParams::from_vector(start.privileged);
  const std::vector<double> back = out.mu.to_vector();
  for (std::size_t i = 0; i < back.size(); ++i) {
    if (back[i] != start.privileged[static_cast<Eigen::Index>(i)]) {
      throw std::logic_error("landing task start: μ component " + names[i] +
                             " does not round-trip (DynamicsParams changed: update DynamicsParams::from_vector)");
    }
  }
  out.plate_angle_rad = start.context[0];
  out.goal = start.goal;
  out.observation_seed = observation_seed(start);
  out.max_physics_steps = static_cast<std::uint64_t>(max_policy_steps(task, TaskMode::kBenchmark)) *
                          static_cast<std::uint64_t>(physics_steps_per_action(task));
  return out;
}

double curriculum_tolerance_scale(const TaskConfig& task, double f) {
  return 1.0 + std::clamp(f, 0.0, 1.0) * (task.tolerance_scale_final - 1.0);
}

GoalTolerance learning_goal_tolerance(const TaskConfig& task, double tolerance_scale) {
  GoalTolerance t = task.tolerance;
  t.position_m *= tolerance_scale;
  t.velocity_mps *= tolerance_scale;
  return t;
}

double learning_reward(const TaskConfig& task, const Eigen::Ref<const Eigen::VectorXd>& achieved,
                       const Eigen::Ref<const Eigen::VectorXd>& desired, double tolerance_scale) {
  if (sparse_reward(achieved, desired, learning_goal_tolerance(task, tolerance_scale)) < 0.5) return 0.0;
  const double limit = task.commit_drop_speed_mps;
  return limit <= 0.0 || commit_drop_speed(achieved, desired) <= limit ? 1.0 : 0.0;
}

bool learning_goal_ends(const TaskConfig& task, const Eigen::Ref<const Eigen::VectorXd>& achieved,
                        const Eigen::Ref<const Eigen::VectorXd>& desired) {
  return task.commit_drop_speed_mps > 0.0 && sparse_reward(achieved, desired, task.tolerance) > 0.5 &&
         commit_drop_speed(achieved, desired) > task.commit_drop_speed_mps;
}

bool in_forbidden_sphere(const TaskConfig& task, const physics::PlateFrame& plate, const Eigen::Vector3d& p_W) {
  const Eigen::Vector3d centre = plate.p_WP_W - task.forbidden_radius_m * plate.normal_W();
  return (p_W - centre).norm() < task.forbidden_radius_m;
}

bool learning_terminal(const TaskConfig& task, const physics::PlateFrame& plate, const Eigen::Vector3d& p_W,
                       const Eigen::Vector3d& p_start_W, bool in_contact) {
  return in_contact || in_forbidden_sphere(task, plate, p_W) || (p_W - p_start_W).norm() > task.out_of_bounds_m;
}

Eigen::VectorXd idle_command(const physics::Airframe& airframe) {
  return Eigen::VectorXd::Constant(static_cast<Eigen::Index>(airframe.rotors.size()), airframe.rotor_speed_min_radps);
}

GoalInFlight::GoalInFlight(const TaskConfig& task, const Goal& goal)
    : period_steps_(static_cast<std::uint64_t>(physics_steps_per_action(task))),
      goal_(goal),
      tolerance_(task.tolerance) {}

void GoalInFlight::observe(std::uint64_t step_index, const physics::RigidBodyState& state, bool contact) {
  contact_ = contact_ || contact;
  if (reached_ || contact_ || step_index % period_steps_ != 0) return;
  reached_ = sparse_reward(achieved_goal(state), goal_, tolerance_) > 0.5;
}

PerchCommit::PerchCommit(const TaskConfig& task, const Goal& goal, const physics::Airframe& airframe)
    : active_(task.commit_at_goal), goal_(task, goal), idle_(training::idle_command(airframe)) {}

void PerchCommit::after_step(const physics::Twin& twin) {
  if (!active_) return;
  goal_.observe(twin.step_index(), twin.state(), twin.camera_contact() || twin.judge().touched_down);
}

LearningEnd::LearningEnd(const TaskConfig& task, const Goal& goal, const physics::PlateFrame& plate,
                         const Eigen::Vector3d& p_start_W, std::optional<double> tolerance_scale)
    : active_(true),
      task_(task),
      goal_(goal),
      plate_(plate),
      p_start_W_(p_start_W),
      scale_(tolerance_scale),
      period_steps_(static_cast<std::uint64_t>(physics_steps_per_action(task))) {}

std::string LearningEnd::after_step(std::uint64_t step_index, const physics::RigidBodyState& state, bool in_contact) {
  if (!active_ || !ended_.empty()) return ended_;
  // LandingTask::after_physics_step: a terminal physics step cuts the tick short.
  if (learning_terminal(task_, plate_, state.p_WB_W, p_start_W_, in_contact)) return ended_ = "learning_terminal";
  if (step_index % period_steps_ != 0) return "";
  // run_episode at the tick's end: no contact in this tick (it would have been terminal), so the
  // state counts; the reward at the trainer's scale, then the goal box's failed end.
  const Goal achieved = achieved_goal(state);
  if (scale_ && learning_reward(task_, achieved, goal_, *scale_) > 0.5) return ended_ = "learning_goal";
  if (learning_goal_ends(task_, achieved, goal_)) return ended_ = "learning_terminal";
  return "";
}

}  // namespace perch::training
