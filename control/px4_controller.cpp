#include "control/px4_controller.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <Eigen/SVD>

#include "physics/rotor_model.h"

namespace perch::control {

namespace {

void require(bool ok, const char* field, double value, const char* rule) {
  if (ok) return;
  std::ostringstream os;
  os << "px4 controller: " << field << " must be " << rule << ", got " << value;
  throw std::invalid_argument(os.str());
}

void require_positive(const Eigen::Vector3d& v, const char* field) {
  for (int i = 0; i < 3; ++i) require(std::isfinite(v[i]) && v[i] > 0.0, field, v[i], "finite and > 0");
}

void require_non_negative(const Eigen::Vector3d& v, const char* field) {
  for (int i = 0; i < 3; ++i) require(std::isfinite(v[i]) && v[i] >= 0.0, field, v[i], "finite and >= 0");
}

/// First-order low-pass gain for a step dt at cutoff fc (fc ≤ 0: no filtering).
double low_pass_alpha(double dt, double cutoff_hz) {
  if (cutoff_hz <= 0.0) return 1.0;
  const double rc = 1.0 / (2.0 * M_PI * cutoff_hz);
  return dt / (dt + rc);
}

/// Quaternion with w ≥ 0 (PX4's Quatf::canonical()).
Eigen::Quaterniond canonical(const Eigen::Quaterniond& q) {
  return q.w() < 0.0 ? Eigen::Quaterniond(-q.w(), -q.x(), -q.y(), -q.z()) : q;
}

/// PX4 ControlMath::limitTilt: rotates body_z toward `up` until its angle to it is ≤ max_angle.
Eigen::Vector3d limit_tilt(const Eigen::Vector3d& body_z, double max_angle, bool& limited) {
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  const double dot = std::clamp(body_z.dot(up), -1.0, 1.0);
  const double angle = std::acos(dot);
  if (angle <= max_angle) return body_z;
  limited = true;
  // Component of body_z orthogonal to up; if there is none (straight down), pick x.
  Eigen::Vector3d rejection = body_z - dot * up;
  if (rejection.squaredNorm() < 1e-12) rejection = Eigen::Vector3d::UnitX();
  return std::cos(max_angle) * up + std::sin(max_angle) * rejection.normalized();
}

/// PX4 ControlMath::bodyzToAttitude in ENU/FLU: z_B along the thrust, heading from yaw through y_C.
Eigen::Quaterniond body_z_to_attitude(Eigen::Vector3d body_z, double yaw) {
  if (body_z.squaredNorm() < 1e-12) body_z = Eigen::Vector3d::UnitZ();
  body_z.normalize();
  const Eigen::Vector3d y_C(-std::sin(yaw), std::cos(yaw), 0.0);
  Eigen::Vector3d body_x = y_C.cross(body_z);
  if (body_z.z() < 0.0) body_x = -body_x;  // keep the nose forward while inverted
  if (std::abs(body_z.z()) < 1e-6) body_x = Eigen::Vector3d(0.0, 0.0, -1.0);
  body_x.normalize();
  const Eigen::Vector3d body_y = body_z.cross(body_x);
  Eigen::Matrix3d R;
  R << body_x, body_y, body_z;
  return Eigen::Quaterniond(R).normalized();
}

}  // namespace

void Px4ControllerParams::validate() const {
  const std::pair<const char*, double> positive[] = {
      {"xy_p (MPC_XY_P)", xy_p},
      {"z_p (MPC_Z_P)", z_p},
      {"xy_vel_p (MPC_XY_VEL_P_ACC)", xy_vel_p},
      {"z_vel_p (MPC_Z_VEL_P_ACC)", z_vel_p},
      {"xy_vel_max_mps (MPC_XY_VEL_MAX)", xy_vel_max_mps},
      {"z_vel_max_up_mps (MPC_Z_VEL_MAX_UP)", z_vel_max_up_mps},
      {"z_vel_max_dn_mps (MPC_Z_VEL_MAX_DN)", z_vel_max_dn_mps},
      {"position_loop_period_s", position_loop_period_s},
  };
  for (const auto& [name, v] : positive) require(std::isfinite(v) && v > 0.0, name, v, "finite and > 0");
  const std::pair<const char*, double> non_negative[] = {
      {"xy_vel_i (MPC_XY_VEL_I_ACC)", xy_vel_i},
      {"xy_vel_d (MPC_XY_VEL_D_ACC)", xy_vel_d},
      {"z_vel_i (MPC_Z_VEL_I_ACC)", z_vel_i},
      {"z_vel_d (MPC_Z_VEL_D_ACC)", z_vel_d},
      {"thr_xy_margin (MPC_THR_XY_MARG)", thr_xy_margin},
      {"velocity_derivative_cutoff_hz", velocity_derivative_cutoff_hz},
      {"gyro_derivative_cutoff_hz", gyro_derivative_cutoff_hz},
  };
  for (const auto& [name, v] : non_negative) require(std::isfinite(v) && v >= 0.0, name, v, "finite and >= 0");
  require(tilt_max_rad > 0.0 && tilt_max_rad < M_PI / 2, "tilt_max_rad (MPC_TILTMAX_AIR)", tilt_max_rad,
          "in (0, pi/2)");
  require(thr_min >= 0.0 && thr_min < thr_max, "thr_min (MPC_THR_MIN)", thr_min, "in [0, thr_max)");
  require(thr_max > 0.0 && thr_max <= 1.0, "thr_max (MPC_THR_MAX)", thr_max, "in (0, 1]");
  require(std::isfinite(hover_thrust) && hover_thrust < thr_max, "hover_thrust (MPC_THR_HOVER)", hover_thrust,
          "< thr_max (<= 0: the nominal airframe's)");
  require(yaw_weight >= 0.0 && yaw_weight <= 1.0, "yaw_weight (MC_YAW_WEIGHT)", yaw_weight, "in [0, 1]");
  require_positive(att_p, "att_p (MC_ROLL_P, MC_PITCH_P, MC_YAW_P)");
  require_positive(rate_max_radps, "rate_max_radps (MC_*RATE_MAX)");
  require_non_negative(rate_p, "rate_p (MC_*RATE_P)");
  require_non_negative(rate_i, "rate_i (MC_*RATE_I)");
  require_non_negative(rate_d, "rate_d (MC_*RATE_D)");
  require_positive(rate_k, "rate_k (MC_*RATE_K)");
  require_non_negative(rate_int_lim, "rate_int_lim (MC_*R_INT_LIM)");
}

Px4Controller::Px4Controller(const physics::Airframe& airframe, const Px4ControllerParams& params)
    : params_(params),
      allocation_(physics::mixer_matrix(airframe), airframe.rotor_speed_min_radps, airframe.rotor_speed_max_radps) {
  params_.validate();
  // PX4's effectiveness matrix is per unit motor output u ∈ [0, 1], thrust linear in u
  // (THR_MDL_FAC = 0): E = mixer · ω_max² ([F, τx, τy, τz] per u_i). Its pseudo-inverse, normalized
  // as ControlAllocationPseudoInverse::updateControlAllocationMatrixScale does, fixes what one unit
  // of normalized torque is in N m: roll and pitch share sqrt(Σ m_i² / (n≠0 / 2)), yaw max |m_i|.
  const double w2_max = airframe.rotor_speed_max_radps * airframe.rotor_speed_max_radps;
  const Eigen::MatrixXd E = physics::mixer_matrix(airframe) * w2_max;
  const Eigen::MatrixXd mix = E.completeOrthogonalDecomposition().pseudoInverse();  // N × 4
  auto rp_scale = [&](int col) {
    int non_zero = 0;
    for (Eigen::Index i = 0; i < mix.rows(); ++i) non_zero += std::abs(mix(i, col)) > 1e-9 ? 1 : 0;
    return non_zero > 0 ? std::sqrt(mix.col(col).squaredNorm() / (non_zero / 2.0)) : 1.0;
  };
  const double s_rp = std::max(rp_scale(1), rp_scale(2));
  const double s_yaw = mix.col(3).cwiseAbs().maxCoeff();
  torque_scale_Nm_ = Eigen::Vector3d(1.0 / s_rp, 1.0 / s_rp, 1.0 / s_yaw);
  max_thrust_N_ = E.row(0).sum();
  const double weight_N = airframe.mass_kg * physics::kGravityMps2;
  hover_thrust_ = params_.hover_thrust > 0.0 ? params_.hover_thrust : weight_N / max_thrust_N_;
  if (!(hover_thrust_ > params_.thr_min && hover_thrust_ < params_.thr_max)) {
    throw std::invalid_argument("px4 controller: hover thrust " + std::to_string(hover_thrust_) +
                                " must lie between thr_min and thr_max (airframe " + airframe.name + ")");
  }
  reset();
}

void Px4Controller::reset() {
  since_position_update_s_ = 0.0;
  initialized_ = false;
  vel_int_.setZero();
  prev_velocity_W_.setZero();
  vel_dot_W_.setZero();
  prev_rate_B_.setZero();
  rate_dot_B_.setZero();
  rate_int_.setZero();
  last_ = Px4ControlOutput{};
  last_.thrust_setpoint_W = Eigen::Vector3d(0.0, 0.0, hover_thrust_);
}

// PositionControl::_positionControl (PX4 v1.15), in W, then the velocity loop.
void Px4Controller::position_and_velocity_control(const physics::RigidBodyState& state,
                                                  const PositionSetpoint& setpoint, double dt, bool& limited) {
  const Px4ControllerParams& p = params_;
  // vel_dot: PX4 low-passes the velocity derivative (MPC_VELD_LP) for the D term.
  if (initialized_) {
    const Eigen::Vector3d raw = (state.v_WB_W - prev_velocity_W_) / dt;
    vel_dot_W_ += low_pass_alpha(dt, p.velocity_derivative_cutoff_hz) * (raw - vel_dot_W_);
  }
  prev_velocity_W_ = state.v_WB_W;

  // P position → velocity setpoint; the horizontal norm limited with the position part first
  // (ControlMath::constrainXY), the vertical limited to [−down, up].
  const Eigen::Vector3d gain_pos(p.xy_p, p.xy_p, p.z_p);
  const Eigen::Vector3d vel_sp_position = (setpoint.p_des_W - state.p_WB_W).cwiseProduct(gain_pos);
  Eigen::Vector3d vel_sp = vel_sp_position + setpoint.v_des_W;
  const Eigen::Vector2d xy_position = vel_sp_position.head<2>();
  const Eigen::Vector2d xy_total = vel_sp.head<2>();
  if (xy_total.norm() > p.xy_vel_max_mps) {
    limited = true;
    // constrainXY: keep as much of the position part as fits, then the feed-forward along it.
    if (xy_position.norm() >= p.xy_vel_max_mps) {
      vel_sp.head<2>() = xy_position.normalized() * p.xy_vel_max_mps;
    } else {
      const Eigen::Vector2d v1 = xy_position;
      const Eigen::Vector2d v2 = xy_total - xy_position;
      // Largest s in [0, 1] with |v1 + s v2| = max.
      const double a = v2.squaredNorm();
      const double b = 2.0 * v1.dot(v2);
      const double c = v1.squaredNorm() - p.xy_vel_max_mps * p.xy_vel_max_mps;
      const double s = a > 0.0 ? (-b + std::sqrt(std::max(0.0, b * b - 4.0 * a * c))) / (2.0 * a) : 0.0;
      vel_sp.head<2>() = v1 + std::clamp(s, 0.0, 1.0) * v2;
    }
  }
  if (vel_sp.z() > p.z_vel_max_up_mps || vel_sp.z() < -p.z_vel_max_dn_mps) limited = true;
  vel_sp.z() = std::clamp(vel_sp.z(), -p.z_vel_max_dn_mps, p.z_vel_max_up_mps);
  last_.velocity_setpoint_W = vel_sp;
  velocity_control(state, setpoint, vel_sp, dt, limited);
}

// PositionControl::_velocityControl and _accelerationControl (PX4 v1.15), in W.
void Px4Controller::velocity_control(const physics::RigidBodyState& state, const PositionSetpoint& setpoint,
                                     const Eigen::Vector3d& vel_sp, double dt, bool& limited) {
  const Px4ControllerParams& p = params_;
  constexpr double g = physics::kGravityMps2;
  // PID velocity → acceleration setpoint (the vertical integral bounded by g).
  vel_int_.z() = std::clamp(vel_int_.z(), -g, g);
  const Eigen::Vector3d gain_p(p.xy_vel_p, p.xy_vel_p, p.z_vel_p);
  const Eigen::Vector3d gain_i(p.xy_vel_i, p.xy_vel_i, p.z_vel_i);
  const Eigen::Vector3d gain_d(p.xy_vel_d, p.xy_vel_d, p.z_vel_d);
  Eigen::Vector3d vel_error = vel_sp - state.v_WB_W;
  const Eigen::Vector3d acc_sp =
      setpoint.a_des_W + vel_error.cwiseProduct(gain_p) + vel_int_ - vel_dot_W_.cwiseProduct(gain_d);

  // Acceleration → thrust vector (MPC_ACC_DECOUPLE: the attitude from horizontal acceleration and g).
  bool tilt_limited = false;
  const Eigen::Vector3d body_z =
      limit_tilt(Eigen::Vector3d(acc_sp.x(), acc_sp.y(), g).normalized(), p.tilt_max_rad, tilt_limited);
  limited = limited || tilt_limited;
  const double thrust_up = hover_thrust_ + acc_sp.z() * (hover_thrust_ / g);  // −thrust_ned_z
  const double collective = std::max(thrust_up / body_z.z(), p.thr_min);
  Eigen::Vector3d thr_sp = body_z * collective;

  // Vertical anti-windup, then vertical priority with a horizontal margin, then the horizontal limit.
  if ((thr_sp.z() <= p.thr_min && vel_error.z() <= 0.0) || (thr_sp.z() >= p.thr_max && vel_error.z() >= 0.0)) {
    vel_error.z() = 0.0;
  }
  const Eigen::Vector2d thr_xy = thr_sp.head<2>();
  const double thr_xy_norm = thr_xy.norm();
  const double allocated_xy = std::min(thr_xy_norm, p.thr_xy_margin);
  const double thr_z_max = std::sqrt(p.thr_max * p.thr_max - allocated_xy * allocated_xy);
  if (thr_sp.z() > thr_z_max) limited = true;
  thr_sp.z() = std::min(thr_sp.z(), thr_z_max);
  const double thr_xy_max_sq = p.thr_max * p.thr_max - thr_sp.z() * thr_sp.z();
  const double thr_xy_max = thr_xy_max_sq > 0.0 ? std::sqrt(thr_xy_max_sq) : 0.0;
  if (thr_xy_norm > thr_xy_max) {
    limited = true;
    thr_sp.head<2>() = thr_xy / thr_xy_norm * thr_xy_max;
  }
  // Tracking anti-windup for the horizontal integral while saturated (Rundqwist 1990).
  const Eigen::Vector2d acc_xy_produced = thr_sp.head<2>() * (g / hover_thrust_);
  if (acc_sp.head<2>().squaredNorm() > acc_xy_produced.squaredNorm()) {
    vel_error.head<2>() -= (2.0 / p.xy_vel_p) * (acc_sp.head<2>() - acc_xy_produced);
  }
  vel_int_ += vel_error.cwiseProduct(gain_i) * dt;

  last_.thrust_setpoint_W = thr_sp;
  last_.attitude_setpoint = body_z_to_attitude(thr_sp, setpoint.yaw_des);
  last_.thrust_normalized = thr_sp.norm();
}

// AttitudeControl::update (PX4 v1.15): tilt first, yaw weighted by MC_YAW_WEIGHT.
Eigen::Vector3d Px4Controller::rate_setpoint(const Eigen::Quaterniond& q, bool& limited) const {
  const Eigen::Quaterniond qd_full = last_.attitude_setpoint;
  const Eigen::Vector3d e_z = q * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d e_z_d = qd_full * Eigen::Vector3d::UnitZ();
  Eigen::Quaterniond qd_red = Eigen::Quaterniond::FromTwoVectors(e_z, e_z_d);
  if (std::abs(qd_red.x()) > 1.0 - 1e-5 || std::abs(qd_red.y()) > 1.0 - 1e-5) {
    qd_red = qd_full;  // thrust exactly opposite: full attitude control
  } else {
    qd_red = qd_red * q;
  }
  Eigen::Quaterniond qd_dyaw = canonical(qd_red.inverse() * qd_full);
  const double w = std::clamp(qd_dyaw.w(), -1.0, 1.0);
  const double z = std::clamp(qd_dyaw.z(), -1.0, 1.0);
  const double yw = params_.yaw_weight;
  const Eigen::Quaterniond qd =
      qd_red * Eigen::Quaterniond(std::cos(yw * std::acos(w)), 0.0, 0.0, std::sin(yw * std::asin(z)));
  const Eigen::Quaterniond qe = canonical(q.inverse() * qd);
  const Eigen::Vector3d eq = 2.0 * qe.vec();
  Eigen::Vector3d gain = params_.att_p;
  if (yw > 1e-4) gain.z() /= yw;  // setProportionalGain compensates the yaw weight
  Eigen::Vector3d rate_sp = eq.cwiseProduct(gain);
  for (int i = 0; i < 3; ++i) {
    if (std::abs(rate_sp[i]) > params_.rate_max_radps[i]) limited = true;
    rate_sp[i] = std::clamp(rate_sp[i], -params_.rate_max_radps[i], params_.rate_max_radps[i]);
  }
  return rate_sp;
}

// RateControl::update (PX4 lib/rate_control): PID with the D term on the filtered angular
// acceleration and the integral faded out for large errors (i_factor, 400°/s).
Eigen::Vector3d Px4Controller::rate_control(const Eigen::Vector3d& rate_sp, const Eigen::Vector3d& rate, double dt) {
  const Px4ControllerParams& p = params_;
  if (initialized_) {
    const Eigen::Vector3d raw = (rate - prev_rate_B_) / dt;
    rate_dot_B_ += low_pass_alpha(dt, p.gyro_derivative_cutoff_hz) * (raw - rate_dot_B_);
  }
  prev_rate_B_ = rate;
  const Eigen::Vector3d kp = p.rate_p.cwiseProduct(p.rate_k);
  const Eigen::Vector3d ki = p.rate_i.cwiseProduct(p.rate_k);
  const Eigen::Vector3d kd = p.rate_d.cwiseProduct(p.rate_k);
  const Eigen::Vector3d error = rate_sp - rate;
  const Eigen::Vector3d torque = kp.cwiseProduct(error) + rate_int_ - kd.cwiseProduct(rate_dot_B_);
  constexpr double kIntegralFadeRadps = 400.0 * M_PI / 180.0;
  for (int i = 0; i < 3; ++i) {
    const double fade = error[i] / kIntegralFadeRadps;
    const double i_factor = std::max(0.0, 1.0 - fade * fade);
    rate_int_[i] = std::clamp(rate_int_[i] + i_factor * ki[i] * error[i] * dt, -p.rate_int_lim[i], p.rate_int_lim[i]);
  }
  return torque;
}

Px4ControlOutput Px4Controller::hover_output(ControllerStatus status) const {
  Px4ControlOutput out;
  out.status = status;
  out.thrust_normalized = hover_thrust_;
  out.thrust_setpoint_W = Eigen::Vector3d(0.0, 0.0, hover_thrust_);
  out.rotor_speed_radps =
      allocation_.allocate(BodyWrench(hover_thrust_ * max_thrust_N_, 0.0, 0.0, 0.0)).rotor_speed_radps;
  return out;
}

Px4ControlOutput Px4Controller::update(const physics::RigidBodyState& state, const PositionSetpoint& setpoint,
                                       double dt) {
  const bool finite_setpoint = setpoint.p_des_W.allFinite() && setpoint.v_des_W.allFinite() &&
                               setpoint.a_des_W.allFinite() && std::isfinite(setpoint.yaw_des);
  if (!state.all_finite() || !(dt > 0.0) || !std::isfinite(dt) || !finite_setpoint) {
    return hover_output(finite_setpoint ? ControllerStatus::kInvalidState : ControllerStatus::kInvalidSetpoint);
  }
  bool limited = false;
  since_position_update_s_ += dt;
  if (!initialized_ || since_position_update_s_ >= params_.position_loop_period_s - 1e-9) {
    const double loop_dt = initialized_ ? since_position_update_s_ : params_.position_loop_period_s;
    position_and_velocity_control(state, setpoint, loop_dt, limited);
    since_position_update_s_ = 0.0;
  }
  last_.rate_setpoint_B = rate_setpoint(state.q_WB.normalized(), limited);
  last_.torque_normalized_B = rate_control(last_.rate_setpoint_B, state.w_WB_B, dt);
  initialized_ = true;

  const BodyWrench wrench(last_.thrust_normalized * max_thrust_N_, last_.torque_normalized_B.x() * torque_scale_Nm_.x(),
                          last_.torque_normalized_B.y() * torque_scale_Nm_.y(),
                          last_.torque_normalized_B.z() * torque_scale_Nm_.z());
  if (!wrench.allFinite()) {
    // A finite but absurd setpoint (e.g. 1e300 m) overflowed: forget the loops' state, fly hover.
    reset();
    return hover_output(ControllerStatus::kInvalidSetpoint);
  }
  const AllocationResult allocation = allocation_.allocate(wrench);
  Px4ControlOutput out = last_;
  out.rotor_speed_radps = allocation.rotor_speed_radps;
  out.status = (limited || allocation.saturated) ? ControllerStatus::kSaturated : ControllerStatus::kOk;
  return out;
}

}  // namespace perch::control
