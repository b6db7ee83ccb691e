#include "twin/participants/episode_spec.h"

#include <cmath>
#include <random>

#include "physics/airframe.h"
#include "physics/twin.h"
#include "training/landing_rules.h"
#include "twin/dds/dds_convert.h"

namespace perch::twin {

physics::DynamicsParams episode_mu(const EpisodeSpec& spec) {
  if (spec.mu) return *spec.mu;
  if (!spec.randomize) return {};
  std::mt19937_64 rng(spec.seed);
  return physics::draw_dynamics(physics::RandomizationRanges{}, rng);
}

perch_msgs::msg::dds_::LandingGoal_ episode_goal(const EpisodeSpec& spec, const physics::Twin& twin) {
  perch_msgs::msg::dds_::LandingGoal_ goal;
  if (spec.goal) {
    goal = *spec.goal;
  } else {
    const Eigen::Vector3d p = physics::landing_point_W(twin.nominal_airframe(), twin.plate());
    const Eigen::Vector3d n = twin.plate().R_WP.col(2);
    goal.p_W({p.x(), p.y(), p.z()});
    goal.z_axis_W({n.x(), n.y(), n.z()});
  }
  goal.episode_id(spec.episode_id);
  goal.plate_angle_rad(twin.scene().plate_angle_rad);
  return goal;
}

EpisodeSpec self_driven_spec(int i, std::uint64_t seed, bool randomize, const Eigen::Vector3d& start_p_WB_W,
                             const std::optional<training::TaskConfig>& task, double plate_angle_rad, bool learning) {
  EpisodeSpec s;
  s.episode_id = static_cast<std::uint64_t>(i) + 1;
  s.seed = seed + static_cast<std::uint64_t>(i);
  s.randomize = randomize;
  s.s0.p_WB_W = start_p_WB_W;
  if (task) {
    const training::TaskEpisodeStart t = training::benchmark_episode_start(*task, plate_angle_rad, s.seed);
    s.s0 = t.s0;
    s.mu = t.mu;
    s.plate_angle_rad = t.plate_angle_rad;
    s.max_steps = t.max_physics_steps;
    LandingGoalMsg g;
    to_msg(t.goal, g);
    s.goal = g;
    s.task_goal = t.goal;
    s.learning = learning;
    if (learning) {
      s.max_steps = static_cast<std::uint64_t>(training::max_policy_steps(*task, training::TaskMode::kLearning)) *
                        static_cast<std::uint64_t>(training::physics_steps_per_action(*task)) +
                    1;
    }
    s.observation_seed = t.observation_seed;
  }
  return s;
}

std::optional<EpisodeSpec> reset_spec(const perch_msgs::msg::dds_::TwinControl_& c, std::size_t rotor_count,
                                      std::uint64_t last_reset_id, std::string& why) {
  const std::string episode = "reset to episode " + std::to_string(c.episode_id());
  if (c.episode_id() <= last_reset_id) {
    why = episode + ", not after episode " + std::to_string(last_reset_id);
    return std::nullopt;
  }
  DroneStateMsg as_state;  // the reset state, checked as a drone state
  to_msg(body_state(c), as_state);
  as_state.rotor_speed_radps().assign(rotor_count, 0.0);
  if (const std::string bad = check(as_state, rotor_count); !bad.empty()) {
    why = episode + ": " + bad;
    return std::nullopt;
  }
  if (!(std::abs(c.plate_angle_rad()) < M_PI / 2)) {
    why = episode + ": plate angle " + std::to_string(c.plate_angle_rad()) + " rad";
    return std::nullopt;
  }
  EpisodeSpec s;
  s.episode_id = c.episode_id();
  s.seed = c.seed();
  s.randomize = c.randomize_dynamics();
  s.max_steps = c.max_steps();
  s.s0 = body_state(as_state);
  s.plate_angle_rad = c.plate_angle_rad();
  s.goal = landing_goal_fields(c);
  return s;
}

}  // namespace perch::twin
