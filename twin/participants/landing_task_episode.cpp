#include "twin/participants/landing_task_episode.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include "training/landing_task.h"

namespace perch::twin {

physics::TwinOptions task_twin_options(const training::TaskConfig& task) {
  physics::TwinOptions options;
  options.dt_s = task.physics_dt_s;
  options.judge.out_of_bounds_m = task.out_of_bounds_m;
  options.time_limit_s = task.episode_time_s + task.run_on_s;
  options.motor_idle_after_touchdown = true;
  return options;
}

TaskEpisodeStart task_episode_start(const training::TaskConfig& task, double angle_rad, std::uint64_t seed) {
  training::LandingTask landing(task, training::LandingTask::Mode::kBenchmark);
  std::mt19937_64 rng(seed);  // as run_benchmark_episode
  const training::EpisodeStart start = landing.sample_start(rng, angle_rad);
  // The state LandingTask::reset puts the twin in (its state_from_features).
  using F = training::LandingFeatures;
  const Eigen::VectorXd& f = start.features;
  TaskEpisodeStart out;
  out.s0.p_WB_W = f.segment<3>(F::kPosition);
  out.s0.v_WB_W = f.segment<3>(F::kVelocity);
  out.s0.q_WB = Eigen::Quaterniond(f[F::kQuaternion], f[F::kQuaternion + 1], f[F::kQuaternion + 2],
                                   f[F::kQuaternion + 3])
                    .normalized();
  out.s0.w_WB_B = f.segment<3>(F::kAngularVelocity);
  if (start.privileged.size() != static_cast<Eigen::Index>(physics::DynamicsParams::names().size()))
    throw std::logic_error("landing task start: μ has " + std::to_string(start.privileged.size()) + " values, expected " +
                           std::to_string(physics::DynamicsParams::names().size()));
  out.mu = physics::DynamicsParams::from_vector(start.privileged);
  const std::vector<double> back = out.mu.to_vector();
  for (std::size_t i = 0; i < back.size(); ++i) {
    if (back[i] != start.privileged[static_cast<Eigen::Index>(i)])
      throw std::logic_error("landing task start: μ component " + physics::DynamicsParams::names()[i] +
                             " does not round-trip (DynamicsParams changed: update DynamicsParams::from_vector)");
  }
  out.plate_angle_rad = start.context[0];
  out.goal = start.goal;
  out.max_physics_steps = static_cast<std::uint64_t>(landing.max_steps()) *
                          static_cast<std::uint64_t>(training::physics_steps_per_action(task));
  return out;
}

PerchCommit::PerchCommit(const training::TaskConfig& task, const training::Goal& goal,
                         const physics::Airframe& airframe)
    : active_(task.commit_at_goal),
      period_steps_(static_cast<std::uint64_t>(training::physics_steps_per_action(task))),
      goal_(goal),
      tolerance_(task.tolerance),
      idle_(Eigen::VectorXd::Constant(static_cast<Eigen::Index>(airframe.rotors.size()), airframe.rotor_speed_min_radps)) {}

void PerchCommit::after_step(const physics::Twin& twin) {
  if (!active_) return;
  camera_touched_ = camera_touched_ || twin.camera_contact();
  if (committed_ || twin.step_index() % period_steps_ != 0) return;
  // LandingTask::step, after the policy step's physics steps: the goal checked once per policy step.
  if (!camera_touched_ && !twin.judge().touched_down &&
      training::sparse_reward(training::achieved_goal(twin.state()), goal_, tolerance_) > 0.5) {
    committed_ = true;
  }
}

}  // namespace perch::twin
