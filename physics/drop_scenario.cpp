#include "physics/drop_scenario.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace perch::physics {

DropPlan plan_drop(const Airframe& airframe, const SceneParams& scene, const DropSpec& spec) {
  auto bad = [](const std::string& field, double v, const std::string& rule) {
    throw std::invalid_argument("drop: " + field + " must be " + rule + ", got " + std::to_string(v));
  };
  if (!(spec.height_m >= 0.0) || !std::isfinite(spec.height_m)) bad("height_m", spec.height_m, ">= 0 m");
  if (!(spec.speed_mps >= 0.0) || !std::isfinite(spec.speed_mps)) bad("speed_mps", spec.speed_mps, ">= 0 m/s");
  if (!(spec.thrust_fraction >= 0.0 && spec.thrust_fraction < 1.0))
    bad("thrust_fraction", spec.thrust_fraction, "in [0, 1)");
  if (!(spec.settle_time_s > 0.0)) bad("settle_time_s", spec.settle_time_s, "> 0 s");

  validate_scene(scene);
  const Airframe& a = airframe;
  const PlateFrame plate = plate_frame(scene);
  const double theta = scene.plate_angle_rad;
  const double g = kGravityMps2;

  // Normal motion: d(t) = h − v0 t − ½ a_n t², a_n = (1 − f) g cos θ toward the plate.
  const double a_n = (1.0 - spec.thrust_fraction) * g * std::cos(theta);
  const double h = spec.height_m, v0 = spec.speed_mps;
  double t_touch = 0.0;
  if (h > 0.0) {
    if (a_n > 0.0) {
      t_touch = (-v0 + std::sqrt(v0 * v0 + 2.0 * a_n * h)) / a_n;
    } else if (v0 > 0.0) {
      t_touch = h / v0;
    } else {
      bad("speed_mps", v0, "> 0 m/s when the thrust cancels gravity along the normal");
    }
  }
  // Tangential motion along y_P (downhill for θ > 0): ÿ = g sin θ. Zero y and ẏ at touchdown.
  const double a_t = g * std::sin(theta);
  const double y0 = 0.5 * a_t * t_touch * t_touch;
  const double vy0 = -a_t * t_touch;

  DropPlan plan;
  plan.planned_touchdown_time_s = t_touch;
  plan.planned_touchdown_speed_mps = v0 + a_n * t_touch;
  plan.s0.q_WB = Eigen::Quaterniond(plate.R_WP).normalized();
  plan.s0.p_WB_W = plate.p_WP_W + plate.R_WP * Eigen::Vector3d(0.0, y0, h + com_height_on_feet_m(a));
  plan.s0.v_WB_W = plate.R_WP * Eigen::Vector3d(0.0, vy0, -v0);
  plan.s0.w_WB_B.setZero();
  // On steep plates the swing starts far downhill, possibly under the ground: refuse that.
  double lowest_z = plan.s0.p_WB_W.z();
  for (const FootSpec& foot : a.feet) {
    lowest_z = std::min(lowest_z, (plan.s0.p_WB_W + plan.s0.q_WB * foot.p_BF_B).z() - foot.radius_m);
  }
  if (lowest_z < 0.05) {
    throw std::invalid_argument("drop: the scripted swing would start " + std::to_string(y0) +
                                " m downhill with its feet at z = " + std::to_string(lowest_z) +
                                " m (below 0.05 m above the ground); use a smaller height (got " + std::to_string(h) +
                                " m) or a larger speed (got " + std::to_string(v0) + " m/s)");
  }
  const double thrust_n = spec.thrust_fraction * a.mass_kg * g * std::cos(theta);
  plan.rotor_speed_radps =
      Eigen::VectorXd::Constant(static_cast<Eigen::Index>(a.rotors.size()), equal_rotor_speed_for_thrust(a, thrust_n));
  return plan;
}

DropPlan plan_drop(const Twin& twin, const DropSpec& spec) { return plan_drop(twin.airframe(), twin.scene(), spec); }

DropResult run_drop(Twin& twin, const DropSpec& spec, const DynamicsParams& mu) {
  DropResult result;
  result.plan = plan_drop(apply(twin.nominal_airframe(), mu), twin.scene(), spec);
  twin.reset(result.plan.s0, mu, result.plan.rotor_speed_radps);
  const double t_end = std::min(result.plan.planned_touchdown_time_s + spec.settle_time_s, twin.options().time_limit_s);
  StepStatus status = StepStatus::kRunning;
  while (status == StepStatus::kRunning && twin.time_s() < t_end - 1e-9) {
    status = twin.step(result.plan.rotor_speed_radps);
  }
  result.report = twin.judge();
  result.final_state = twin.state();
  result.steps = twin.step_index();
  return result;
}

}  // namespace perch::physics
