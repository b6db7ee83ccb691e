#include "control/safe_descent.h"

#include <stdexcept>
#include <utility>

namespace perch::control {
namespace {

GeometricControllerParams with_large_angle_error(GeometricControllerParams gains) {
  gains.large_angle_attitude_error = true;
  return gains;
}

}  // namespace

void SafeDescentParams::validate(const std::string& where) const {
  if (!(descent_speed_mps > 0.0)) {
    throw std::invalid_argument(where + ": descent_speed_mps must be > 0 m/s, got " +
                                std::to_string(descent_speed_mps));
  }
}

SafeDescent::SafeDescent(const physics::Airframe& nominal_airframe, GeometricControllerParams gains,
                         SafeDescentParams params)
    : params_(params), controller_(nominal_airframe, with_large_angle_error(std::move(gains))) {
  params_.validate("safe descent for airframe " + nominal_airframe.name);
}

void SafeDescent::engage(const physics::RigidBodyState& state) {
  engaged_ = true;
  holding_ = false;
  hold_p_W_ = state.p_WB_W;
  controller_.reset();
}

void SafeDescent::hold(const physics::RigidBodyState& state) {
  engage(state);
  holding_ = true;
}

ControlOutput SafeDescent::update(const physics::RigidBodyState& state, double dt) {
  if (!engaged_) engage(state);
  ErrorSetpoint e;  // error form, eq. 1.14–1.15
  if (holding_) {
    // The hold: brake to a stop at p_hold.
    e.e_p_W = state.p_WB_W - hold_p_W_;
    e.e_v_W = state.v_WB_W;
  } else {
    // The descent: hold x, y; sink at descent_speed_mps; no z position term.
    e.e_p_W = Eigen::Vector3d(state.p_WB_W.x() - hold_p_W_.x(), state.p_WB_W.y() - hold_p_W_.y(), 0.0);
    e.e_v_W = state.v_WB_W - Eigen::Vector3d(0.0, 0.0, -params_.descent_speed_mps);
  }
  return controller_.update(state, e, dt);
}

}  // namespace perch::control
