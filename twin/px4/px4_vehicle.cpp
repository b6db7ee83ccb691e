#include "twin/px4/px4_vehicle.h"

#include <cmath>
#include <stdexcept>

#include "control/step_response.h"

namespace perch::twin::px4 {

void Px4VehicleOptions::validate() const {
  controller.validate();
  commander.validate();
  if (!(land_speed_mps > 0.0 && std::isfinite(land_speed_mps))) {
    throw std::invalid_argument("px4 vehicle: MPC_LAND_SPEED must be > 0 m/s, got " + std::to_string(land_speed_mps));
  }
}

void set_px4_parameter(Px4VehicleOptions& o, const std::string& name, double value) {
  if (!std::isfinite(value)) throw std::invalid_argument("PX4 parameter " + name + ": value must be finite");
  control::Px4ControllerParams& c = o.controller;
  constexpr double kDeg = M_PI / 180.0;
  struct Entry {
    const char* name;
    double* field;
    double scale;
  };
  const Entry entries[] = {
      {"MPC_XY_P", &c.xy_p, 1.0},
      {"MPC_Z_P", &c.z_p, 1.0},
      {"MPC_XY_VEL_P_ACC", &c.xy_vel_p, 1.0},
      {"MPC_XY_VEL_I_ACC", &c.xy_vel_i, 1.0},
      {"MPC_XY_VEL_D_ACC", &c.xy_vel_d, 1.0},
      {"MPC_Z_VEL_P_ACC", &c.z_vel_p, 1.0},
      {"MPC_Z_VEL_I_ACC", &c.z_vel_i, 1.0},
      {"MPC_Z_VEL_D_ACC", &c.z_vel_d, 1.0},
      {"MPC_XY_VEL_MAX", &c.xy_vel_max_mps, 1.0},
      {"MPC_Z_VEL_MAX_UP", &c.z_vel_max_up_mps, 1.0},
      {"MPC_Z_VEL_MAX_DN", &c.z_vel_max_dn_mps, 1.0},
      {"MPC_TILTMAX_AIR", &c.tilt_max_rad, kDeg},
      {"MPC_THR_MIN", &c.thr_min, 1.0},
      {"MPC_THR_MAX", &c.thr_max, 1.0},
      {"MPC_THR_HOVER", &c.hover_thrust, 1.0},
      {"MPC_THR_XY_MARG", &c.thr_xy_margin, 1.0},
      {"MPC_LAND_SPEED", &o.land_speed_mps, 1.0},
      {"MC_ROLL_P", &c.att_p.x(), 1.0},
      {"MC_PITCH_P", &c.att_p.y(), 1.0},
      {"MC_YAW_P", &c.att_p.z(), 1.0},
      {"MC_YAW_WEIGHT", &c.yaw_weight, 1.0},
      {"MC_ROLLRATE_P", &c.rate_p.x(), 1.0},
      {"MC_PITCHRATE_P", &c.rate_p.y(), 1.0},
      {"MC_YAWRATE_P", &c.rate_p.z(), 1.0},
      {"MC_ROLLRATE_I", &c.rate_i.x(), 1.0},
      {"MC_PITCHRATE_I", &c.rate_i.y(), 1.0},
      {"MC_YAWRATE_I", &c.rate_i.z(), 1.0},
      {"MC_ROLLRATE_D", &c.rate_d.x(), 1.0},
      {"MC_PITCHRATE_D", &c.rate_d.y(), 1.0},
      {"MC_YAWRATE_D", &c.rate_d.z(), 1.0},
      {"MC_ROLLRATE_K", &c.rate_k.x(), 1.0},
      {"MC_PITCHRATE_K", &c.rate_k.y(), 1.0},
      {"MC_YAWRATE_K", &c.rate_k.z(), 1.0},
      {"MC_ROLLRATE_MAX", &c.rate_max_radps.x(), kDeg},
      {"MC_PITCHRATE_MAX", &c.rate_max_radps.y(), kDeg},
      {"MC_YAWRATE_MAX", &c.rate_max_radps.z(), kDeg},
      {"MC_RR_INT_LIM", &c.rate_int_lim.x(), 1.0},
      {"MC_PR_INT_LIM", &c.rate_int_lim.y(), 1.0},
      {"MC_YR_INT_LIM", &c.rate_int_lim.z(), 1.0},
      {"COM_OF_LOSS_T", &o.commander.offboard_loss_timeout_s, 1.0},
      {"COM_DISARM_LAND", &o.commander.disarm_after_land_s, 1.0},
  };
  for (const Entry& e : entries) {
    if (name == e.name) {
      *e.field = value * e.scale;
      return;
    }
  }
  if (name == "COM_OBL_RC_ACT") {
    o.commander.offboard_loss_action = static_cast<int>(std::lround(value));
    return;
  }
  std::string known;
  for (const Entry& e : entries) known += std::string(known.empty() ? "" : ", ") + e.name;
  throw std::invalid_argument("PX4 parameter '" + name + "' is not modelled by px4-sim (known: " + known +
                              ", COM_OBL_RC_ACT)");
}

Px4Vehicle::Px4Vehicle(const physics::Airframe& airframe, const physics::SceneParams& scene,
                       const Px4VehicleOptions& options)
    : options_(options),
      twin_(airframe, scene, options.twin),
      controller_(airframe, options.controller),
      commander_(options.commander, true, NavState::kPosCtl) {
  options_.validate();
  rotor_cmd_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(airframe.rotors.size()));
  idle_cmd_ =
      Eigen::VectorXd::Constant(static_cast<Eigen::Index>(airframe.rotors.size()), airframe.rotor_speed_min_radps);
}

void Px4Vehicle::reset(const physics::RigidBodyState& s0, const physics::DynamicsParams& mu, double plate_angle_rad,
                       double clock_s) {
  twin_.set_plate_angle(plate_angle_rad);
  twin_.reset(s0, mu);
  controller_.reset();
  clock0_s_ = clock_s;
  commander_ = Commander(options_.commander, true, NavState::kPosCtl);
  offboard_.reset();
  landed_ = false;
  resting_s_ = 0.0;
  was_armed_ = true;
  enter_mode(NavState::kPosCtl);
}

void Px4Vehicle::enter_mode(NavState mode) {
  mode_ = mode;
  const physics::RigidBodyState& s = twin_.state();
  hold_ =
      control::PositionSetpoint{s.p_WB_W, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), control::yaw_of(s.q_WB)};
}

void Px4Vehicle::on_offboard_heartbeat(bool position, bool other_levels) {
  commander_.on_offboard_heartbeat(clock_s(), position, other_levels);
}

bool Px4Vehicle::on_trajectory_setpoint(const control::PositionSetpoint& setpoint_W) {
  if (!setpoint_W.p_des_W.allFinite() || !std::isfinite(setpoint_W.yaw_des)) return false;
  control::PositionSetpoint sp = setpoint_W;
  if (!sp.v_des_W.allFinite()) sp.v_des_W.setZero();  // NaN feed-forward = none (PX4's addIfNotNan)
  if (!sp.a_des_W.allFinite()) sp.a_des_W.setZero();
  offboard_ = sp;
  return true;
}

CommandResult Px4Vehicle::on_command(std::uint32_t command, float param1, float param2) {
  return commander_.on_command(clock_s(), command, param1, param2, landed_);
}

physics::StepStatus Px4Vehicle::step() {
  commander_.update(clock_s(), landed_);
  if (commander_.nav_state() != mode_) enter_mode(commander_.nav_state());
  if (commander_.armed() && !was_armed_) controller_.reset();  // PX4 resets its loops on arming
  was_armed_ = commander_.armed();

  const physics::RigidBodyState& s = twin_.state();
  control::PositionSetpoint sp = hold_;
  if (mode_ == NavState::kOffboard && offboard_) sp = *offboard_;
  if (mode_ == NavState::kAutoLand) {
    sp.p_des_W.z() = s.p_WB_W.z();  // no vertical position error: the descent is a velocity
    sp.v_des_W = Eigen::Vector3d(0.0, 0.0, -options_.land_speed_mps);
  }
  const control::Px4ControlOutput out = controller_.update(s, sp, twin_.options().dt_s);
  if (commander_.armed() && !landed_) {
    rotor_cmd_ = out.rotor_speed_radps;
  } else {
    rotor_cmd_ = idle_cmd_;  // disarmed, or the land detector's idle after touchdown
  }
  const physics::StepStatus status = twin_.step(rotor_cmd_);
  const physics::RigidBodyState& after = twin_.state();
  // Land detector: contact with the vehicle nearly at rest for kLandTriggerS (PX4's LNDMC_TRIG_TIME);
  // it clears when the contact ends (a bounce, a takeoff).
  const bool contact = twin_.contacts().any();
  if (contact && after.v_WB_W.norm() < kLandedSpeedMps && after.w_WB_B.norm() < 0.5) {
    resting_s_ += twin_.options().dt_s;
  } else {
    resting_s_ = 0.0;
  }
  if (!contact) landed_ = false;
  if (resting_s_ >= kLandTriggerS) landed_ = true;
  return status;
}

}  // namespace perch::twin::px4
