#include "control/step_response.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "control/closed_loop.h"
#include "physics/scene.h"

namespace perch::control {

const char* to_string(StepAxis axis) {
  switch (axis) {
    case StepAxis::kX: return "x";
    case StepAxis::kY: return "y";
    case StepAxis::kZ: return "z";
    case StepAxis::kYaw: return "yaw";
  }
  return "unknown";
}

StepAxis parse_step_axis(const std::string& name) {
  if (name == "x") return StepAxis::kX;
  if (name == "y") return StepAxis::kY;
  if (name == "z") return StepAxis::kZ;
  if (name == "yaw") return StepAxis::kYaw;
  throw std::invalid_argument("step axis must be one of x, y, z, yaw; got '" + name + "'");
}

void StepResponseSpec::validate() const {
  std::ostringstream msg;
  if (!std::isfinite(step)) {
    msg << "step response: step must be finite, got " << step;
  } else if (!(duration_s > 0.0 && std::isfinite(duration_s))) {
    msg << "step response: duration_s must be > 0 s, got " << duration_s;
  } else if (!(settle_band > 0.0 && std::isfinite(settle_band))) {
    msg << "step response: settle_band must be > 0, got " << settle_band;
  } else if (!start_W.allFinite() || start_W.z() <= 0.5) {
    msg << "step response: start_W must be finite and above 0.5 m, got z = " << start_W.z();
  } else if (!(std::abs(initial_roll_rad) < 3.0)) {
    msg << "step response: |initial_roll_rad| must be < 3 rad, got " << initial_roll_rad;
  } else {
    return;
  }
  throw std::invalid_argument(msg.str());
}

double yaw_of(const Eigen::Quaterniond& q_WB) {
  const Eigen::Vector3d x_B = q_WB * Eigen::Vector3d::UnitX();
  return std::atan2(x_B.y(), x_B.x());
}

StepResponseMetrics measure_step_response(const physics::Airframe& airframe, const GeometricControllerParams& gains,
                                          const StepResponseSpec& spec) {
  spec.validate();
  ClosedLoopOptions options;
  options.physics_steps_per_policy_step = 1;  // sample (and hold the setpoint) at every physics step
  physics::TwinOptions twin_options;
  twin_options.time_limit_s = spec.duration_s + 1.0;
  ClosedLoop loop(airframe, physics::SceneParams{}, gains, options, twin_options);

  physics::RigidBodyState s0;
  s0.p_WB_W = spec.start_W;
  s0.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(spec.initial_roll_rad, Eigen::Vector3d::UnitX()));
  loop.reset(s0, spec.mu);

  PositionSetpoint sp;
  sp.p_des_W = spec.start_W;
  const int axis_index = spec.axis == StepAxis::kX ? 0 : spec.axis == StepAxis::kY ? 1 : 2;
  if (spec.axis == StepAxis::kYaw) {
    sp.yaw_des = spec.step;
  } else {
    sp.p_des_W(axis_index) += spec.step;
  }

  StepResponseMetrics m;
  const double dt = loop.twin().options().dt_s;
  const int n_steps = static_cast<int>(std::lround(spec.duration_s / dt));
  double t10 = -1.0;
  double t90 = -1.0;
  double last_outside_s = 0.0;
  bool ever_inside = false;
  double error = 0.0;
  for (int k = 0; k < n_steps; ++k) {
    const PolicyStepRecord r = loop.step(sp);
    const physics::RigidBodyState& s = r.next_state;
    const double t = (k + 1) * dt;
    if (!s.all_finite() || !r.rotor_speed_cmd_radps.allFinite()) {
      m.finite = false;
      break;
    }
    // Progress along the stepped coordinate, 0 at the start, 1 at the target.
    double progress = 0.0;
    Eigen::Vector3d cross = s.p_WB_W - sp.p_des_W;
    if (spec.axis == StepAxis::kYaw) {
      error = std::remainder(yaw_of(s.q_WB) - sp.yaw_des, 2.0 * M_PI);
      progress = spec.step != 0.0 ? 1.0 + error / spec.step : 1.0;
    } else {
      error = s.p_WB_W(axis_index) - sp.p_des_W(axis_index);
      progress = spec.step != 0.0 ? (s.p_WB_W(axis_index) - spec.start_W(axis_index)) / spec.step : 1.0;
      cross(axis_index) = 0.0;
      m.max_abs_yaw_rad = std::max(m.max_abs_yaw_rad, std::abs(yaw_of(s.q_WB)));
    }
    m.max_cross_error_m = std::max(m.max_cross_error_m, cross.cwiseAbs().maxCoeff());
    m.max_tilt_rad = std::max(m.max_tilt_rad, std::acos(std::clamp(s.z_B_W().z(), -1.0, 1.0)));
    if (t10 < 0.0 && progress >= 0.1) t10 = t;
    if (t90 < 0.0 && progress >= 0.9) t90 = t;
    m.overshoot_pct = std::max(m.overshoot_pct, 100.0 * (progress - 1.0));
    if (std::abs(error) > spec.settle_band) {
      last_outside_s = t;
      ever_inside = false;
    } else {
      ever_inside = true;
    }
    m.final_speed_mps = s.v_WB_W.norm();
    m.final_position_error_m = (s.p_WB_W - sp.p_des_W).norm();
  }
  m.rise_time_s = (spec.step != 0.0 && t10 >= 0.0 && t90 >= 0.0) ? t90 - t10 : -1.0;
  m.settling_time_s = (m.finite && ever_inside) ? last_outside_s : -1.0;
  m.final_error = std::abs(error);
  return m;
}

}  // namespace perch::control
