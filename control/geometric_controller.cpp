#include "control/geometric_controller.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include <toml++/toml.h>

#include "physics/data_dir.h"
#include "physics/drag_model.h"

namespace perch::control {
namespace {

Eigen::Vector3d vee(const Eigen::Matrix3d& skew) { return {skew(2, 1), skew(0, 2), skew(1, 0)}; }

void require_positive(const Eigen::Vector3d& v, const char* field, const std::string& where) {
  if (!v.allFinite() || (v.array() <= 0.0).any()) {
    std::ostringstream msg;
    msg << where << ": " << field << " must be finite and > 0 on every axis, got [" << v.transpose() << "]";
    throw std::invalid_argument(msg.str());
  }
}

void require_range(double value, double lo_excl, double hi_excl, const char* field, const std::string& where) {
  if (!(value > lo_excl && value < hi_excl)) {
    std::ostringstream msg;
    msg << where << ": " << field << " must be in (" << lo_excl << ", " << hi_excl << "), got " << value;
    throw std::invalid_argument(msg.str());
  }
}

// Reads `[table] key = [x, y, z]`; a missing key keeps the default.
Eigen::Vector3d read_vec3(const toml::table& root, const char* table, const char* key, const Eigen::Vector3d& fallback,
                          const std::string& where) {
  const auto node = root[table][key];
  if (!node) return fallback;
  const toml::array* arr = node.as_array();
  if (arr == nullptr || arr->size() != 3) {
    throw std::runtime_error(where + ": " + table + "." + key + " must be an array of 3 numbers");
  }
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    const auto x = (*arr)[static_cast<std::size_t>(i)].value<double>();
    if (!x) throw std::runtime_error(where + ": " + table + "." + key + "[" + std::to_string(i) + "] is not a number");
    v(i) = *x;
  }
  return v;
}

double read_double(const toml::table& root, const char* table, const char* key, double fallback,
                   const std::string& where) {
  const auto node = root[table][key];
  if (!node) return fallback;
  const auto x = node.value<double>();
  if (!x) throw std::runtime_error(where + ": " + table + "." + key + " is not a number");
  return *x;
}

}  // namespace

void GeometricControllerParams::validate(const std::string& where) const {
  require_positive(k_p_Npm, "k_p_Npm", where);
  require_positive(k_v_Nspm, "k_v_Nspm", where);
  require_positive(k_r_Nmprad, "k_r_Nmprad", where);
  require_positive(k_w_Nmsprad, "k_w_Nmsprad", where);
  require_range(max_tilt_rad, 0.0, std::numbers::pi / 2.0, "max_tilt_rad", where);
  require_range(max_position_error_m, 0.0, 1e6, "max_position_error_m", where);
  require_range(max_velocity_error_mps, 0.0, 1e6, "max_velocity_error_mps", where);
  if (!(min_vertical_force_ratio > 0.0 && min_vertical_force_ratio < 1.0)) {
    std::ostringstream msg;
    msg << where << ": min_vertical_force_ratio must be in (0, 1), got " << min_vertical_force_ratio;
    throw std::invalid_argument(msg.str());
  }
  require_range(max_desired_rate_radps, 0.0, 1e6, "max_desired_rate_radps", where);
}

GeometricControllerParams load_controller_params(const std::filesystem::path& file) {
  const std::string where = "controller gains " + file.string();
  toml::table root;
  try {
    root = toml::parse_file(file.string());
  } catch (const toml::parse_error& e) {
    std::ostringstream msg;
    msg << where << ": " << e.description() << " at line " << e.source().begin.line;
    throw std::runtime_error(msg.str());
  }
  GeometricControllerParams p;
  p.k_p_Npm = read_vec3(root, "position", "k_p_Npm", p.k_p_Npm, where);
  p.k_v_Nspm = read_vec3(root, "position", "k_v_Nspm", p.k_v_Nspm, where);
  p.k_r_Nmprad = read_vec3(root, "attitude", "k_r_Nmprad", p.k_r_Nmprad, where);
  p.k_w_Nmsprad = read_vec3(root, "attitude", "k_w_Nmsprad", p.k_w_Nmsprad, where);
  p.max_tilt_rad = read_double(root, "limits", "max_tilt_rad", p.max_tilt_rad, where);
  p.max_position_error_m = read_double(root, "limits", "max_position_error_m", p.max_position_error_m, where);
  p.max_velocity_error_mps = read_double(root, "limits", "max_velocity_error_mps", p.max_velocity_error_mps, where);
  p.min_vertical_force_ratio =
      read_double(root, "limits", "min_vertical_force_ratio", p.min_vertical_force_ratio, where);
  p.max_desired_rate_radps = read_double(root, "limits", "max_desired_rate_radps", p.max_desired_rate_radps, where);
  if (const auto node = root["attitude"]["large_angle_error"]) {
    const auto b = node.value<bool>();
    if (!b) throw std::runtime_error(where + ": attitude.large_angle_error must be true or false");
    p.large_angle_attitude_error = *b;
  }
  if (const auto node = root["model"]["drag_compensation"]) {
    const auto b = node.value<bool>();
    if (!b) throw std::runtime_error(where + ": model.drag_compensation must be true or false");
    p.drag_compensation = *b;
  }
  try {
    p.validate(where);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
  return p;
}

GeometricControllerParams load_controller_params_by_name(const std::string& airframe_name) {
  const std::filesystem::path file = physics::data_dir() / "control" / "gains" / (airframe_name + ".toml");
  if (!std::filesystem::exists(file)) {
    throw std::runtime_error("controller gains: no gains file for airframe '" + airframe_name + "' (looked for " +
                             file.string() + ")");
  }
  GeometricControllerParams params = load_controller_params(file);
  const auto declared = toml::parse_file(file.string())["airframe"].value<std::string>();
  if (declared && *declared != airframe_name) {
    throw std::runtime_error("controller gains " + file.string() + ": declares airframe '" + *declared +
                             "', expected '" + airframe_name + "'");
  }
  return params;
}

ErrorSetpoint to_error_form(const physics::RigidBodyState& state, const PositionSetpoint& sp) {
  // eq. 1.14–1.15
  return ErrorSetpoint{state.p_WB_W - sp.p_des_W, state.v_WB_W - sp.v_des_W, sp.a_des_W, sp.yaw_des};
}

const char* to_string(ControllerStatus status) {
  switch (status) {
    case ControllerStatus::kOk: return "ok";
    case ControllerStatus::kSaturated: return "saturated";
    case ControllerStatus::kInvalidSetpoint: return "invalid_setpoint";
    case ControllerStatus::kInvalidState: return "invalid_state";
  }
  return "unknown";
}

GeometricController::GeometricController(const physics::Airframe& airframe, const GeometricControllerParams& params)
    : params_(params),
      allocation_(physics::mixer_matrix(airframe), airframe.rotor_speed_min_radps, airframe.rotor_speed_max_radps),
      nominal_(airframe),
      mass_kg_(airframe.mass_kg) {
  params_.validate("controller for airframe " + airframe.name);
  if (!(mass_kg_ > 0.0)) {
    throw std::invalid_argument("controller for airframe " + airframe.name + ": mass_kg must be > 0, got " +
                                std::to_string(mass_kg_));
  }
  hover_ = allocation_.allocate(BodyWrench(mass_kg_ * physics::kGravityMps2, 0.0, 0.0, 0.0)).rotor_speed_radps;
}

void GeometricController::reset() {
  has_prev_R_des_ = false;
  prev_R_des_.setIdentity();
  has_last_valid_ = false;
  last_valid_ = PositionSetpoint{};
}

ControlOutput GeometricController::hover_output(ControllerStatus status) const {
  ControlOutput out;
  out.status = status;
  out.allocation = allocation_.allocate(BodyWrench(mass_kg_ * physics::kGravityMps2, 0.0, 0.0, 0.0));
  out.rotor_speed_radps = out.allocation.rotor_speed_radps;
  out.thrust_N = mass_kg_ * physics::kGravityMps2;
  out.f_des_W = Eigen::Vector3d(0.0, 0.0, out.thrust_N);
  return out;
}

namespace {
bool state_usable(const physics::RigidBodyState& s, double dt) {
  return s.all_finite() && s.q_WB.norm() > 1e-6 && std::isfinite(dt) && dt > 0.0;
}
bool finite(const PositionSetpoint& sp) {
  return sp.p_des_W.allFinite() && sp.v_des_W.allFinite() && sp.a_des_W.allFinite() && std::isfinite(sp.yaw_des);
}
bool finite(const ErrorSetpoint& sp) {
  return sp.e_p_W.allFinite() && sp.e_v_W.allFinite() && sp.a_des_W.allFinite() && std::isfinite(sp.yaw_des);
}
}  // namespace

ControlOutput GeometricController::update(const physics::RigidBodyState& state, const PositionSetpoint& setpoint,
                                          double dt) {
  if (!state_usable(state, dt)) return hover_output(ControllerStatus::kInvalidState);
  if (!finite(setpoint)) return fly_last_valid(state, dt);
  has_last_valid_ = true;
  last_valid_ = setpoint;
  return compute(state, to_error_form(state, setpoint), dt, ControllerStatus::kOk);
}

ControlOutput GeometricController::update(const physics::RigidBodyState& state, const ErrorSetpoint& setpoint,
                                          double dt) {
  if (!state_usable(state, dt)) return hover_output(ControllerStatus::kInvalidState);
  if (!finite(setpoint)) return fly_last_valid(state, dt);
  has_last_valid_ = true;
  last_valid_ = PositionSetpoint{state.p_WB_W - setpoint.e_p_W, state.v_WB_W - setpoint.e_v_W, setpoint.a_des_W,
                                 setpoint.yaw_des};
  return compute(state, setpoint, dt, ControllerStatus::kOk);
}

ControlOutput GeometricController::fly_last_valid(const physics::RigidBodyState& state, double dt) {
  if (!has_last_valid_) {
    // Nothing valid since reset(): hold the current position.
    has_last_valid_ = true;
    last_valid_ = PositionSetpoint{state.p_WB_W, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0.0};
  }
  return compute(state, to_error_form(state, last_valid_), dt, ControllerStatus::kInvalidSetpoint);
}

Eigen::Vector3d GeometricController::desired_force(const physics::RigidBodyState& state, const ErrorSetpoint& e,
                                                   bool& limited) const {
  const GeometricControllerParams& p = params_;
  // eq. 1.14–1.15, clipped so extreme errors stay bounded.
  const Eigen::Vector3d e_p = e.e_p_W.cwiseMax(-p.max_position_error_m).cwiseMin(p.max_position_error_m);
  const Eigen::Vector3d e_v = e.e_v_W.cwiseMax(-p.max_velocity_error_mps).cwiseMin(p.max_velocity_error_mps);
  limited = limited || e_p != e.e_p_W || e_v != e.e_v_W;

  // eq. 1.16: F_des = −K_p e_p − K_v e_v + (compensation of F_g) + (compensation of F_drag) + m r̈_des.
  // The thesis writes "+F_g + F_drag" for the terms that cancel gravity (eq. 1.3) and drag
  // (eq. 1.4–1.5); cancelling means adding m g z_W and subtracting the predicted drag.
  Eigen::Vector3d f_des = -p.k_p_Npm.cwiseProduct(e_p) - p.k_v_Nspm.cwiseProduct(e_v) +
                          Eigen::Vector3d(0.0, 0.0, mass_kg_ * physics::kGravityMps2) + mass_kg_ * e.a_des_W;
  if (p.drag_compensation) {
    f_des -= physics::drag_force_W(nominal_, state.q_WB.normalized(), state.v_WB_W);  // eq. 1.4–1.5
  }

  // Limits: the force never points below a minimum upward component, nor tilts past max_tilt.
  const double f_z_min = p.min_vertical_force_ratio * mass_kg_ * physics::kGravityMps2;
  if (f_des.z() < f_z_min) {
    f_des.z() = f_z_min;
    limited = true;
  }
  const double f_h_max = f_des.z() * std::tan(p.max_tilt_rad);
  const double f_h = f_des.head<2>().norm();
  if (f_h > f_h_max) {
    f_des.head<2>() *= f_h_max / f_h;
    limited = true;
  }
  return f_des;
}

Eigen::Vector3d GeometricController::desired_rate(const Eigen::Matrix3d& R_des, double dt) {
  // R_des,k-1ᵀ R_des,k = exp(ω̂_des dt), expressed in the desired frame; clipped (see params).
  Eigen::Vector3d w_des = Eigen::Vector3d::Zero();
  if (has_prev_R_des_) {
    const Eigen::AngleAxisd step(prev_R_des_.transpose() * R_des);
    w_des = step.axis() * (step.angle() / dt);
    const double n = w_des.norm();
    if (n > params_.max_desired_rate_radps) w_des *= params_.max_desired_rate_radps / n;
  }
  prev_R_des_ = R_des;
  has_prev_R_des_ = true;
  return w_des;
}

ControlOutput GeometricController::compute(const physics::RigidBodyState& state, const ErrorSetpoint& e, double dt,
                                           ControllerStatus status_in) {
  const GeometricControllerParams& p = params_;
  ControlOutput out;
  out.status = status_in;
  bool limited = false;
  const Eigen::Matrix3d R = state.q_WB.normalized().toRotationMatrix();
  const Eigen::Vector3d z_b = R.col(2);
  const Eigen::Vector3d f_des = desired_force(state, e, limited);
  out.f_des_W = f_des;

  // eq. 1.17: thrust is the projection on the current body z axis (rotors cannot pull).
  out.thrust_N = std::max(f_des.dot(z_b), 0.0);

  // Desired attitude: z_des along F_des, x_des as close to the yaw heading as z_des allows.
  const Eigen::Vector3d z_des = f_des.normalized();
  const Eigen::Vector3d x_heading(std::cos(e.yaw_des), std::sin(e.yaw_des), 0.0);
  const Eigen::Vector3d y_des = z_des.cross(x_heading).normalized();
  const Eigen::Vector3d x_des = y_des.cross(z_des);
  Eigen::Matrix3d R_des;
  R_des << x_des, y_des, z_des;
  out.R_des = R_des;

  const Eigen::Vector3d w_des = desired_rate(R_des, dt);  // eq. 1.19

  // eq. 1.18: attitude error, vee of the skew part of R_desᵀ R (size sin θ).
  const Eigen::Matrix3d R_err = R_des.transpose() * R;
  out.e_R = 0.5 * vee(R_err - R_err.transpose());
  if (p.large_angle_attitude_error) {
    // 1 + tr(R_err) = 4 cos²(θ/2): dividing by cos(θ/2) gives size 2 sin(θ/2) (see params). The
    // floor only guards the exact θ = π, where sin θ is 0 as well (no preferred axis there).
    const double cos_half = 0.5 * std::sqrt(std::max(1.0 + R_err.trace(), 0.0));
    out.e_R /= std::max(cos_half, 1e-9);
  }
  // eq. 1.19: rate error in B; ω_des is carried from the desired frame into B (Lee et al. [35]).
  out.e_w_B = state.w_WB_B - R.transpose() * R_des * w_des;
  // eq. 1.20
  out.tau_B = -p.k_r_Nmprad.cwiseProduct(out.e_R) - p.k_w_Nmsprad.cwiseProduct(out.e_w_B);

  // eq. 1.1 inverted, with the allocation's saturation priority.
  out.allocation = allocation_.allocate(BodyWrench(out.thrust_N, out.tau_B.x(), out.tau_B.y(), out.tau_B.z()));
  out.rotor_speed_radps = out.allocation.rotor_speed_radps;
  if (out.status == ControllerStatus::kOk && (limited || out.allocation.saturated)) {
    out.status = ControllerStatus::kSaturated;
  }
  return out;
}

}  // namespace perch::control
