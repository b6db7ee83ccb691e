#include "control/policy_action.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace perch::control {

Eigen::Vector2d clip_action(const Eigen::Vector2d& a) {
  Eigen::Vector2d out;
  for (int i = 0; i < 2; ++i) out(i) = std::isnan(a(i)) ? 0.0 : std::clamp(a(i), -1.0, 1.0);
  return out;
}

ErrorSetpoint action_to_error(const Eigen::Vector2d& a, const physics::RigidBodyState& state,
                              const PolicyActionParams& params) {
  const Eigen::Vector2d ac = clip_action(a);
  ErrorSetpoint e;
  // §6.1.3: e_p = [x, s a0, s a1] (x measured from x_des), e_v = ṙ.
  e.e_p_W = Eigen::Vector3d(state.p_WB_W.x() - params.x_des_m, params.scale_m * ac(0), params.scale_m * ac(1));
  e.e_v_W = state.v_WB_W;
  e.a_des_W.setZero();
  e.yaw_des = params.yaw_des_rad;
  return e;
}

PositionSetpoint action_to_setpoint(const Eigen::Vector2d& a, const physics::RigidBodyState& state,
                                    const PolicyActionParams& params) {
  const Eigen::Vector2d ac = clip_action(a);
  PositionSetpoint sp;
  // p_des = p − e_p; x_des is written directly so it is exact.
  sp.p_des_W = Eigen::Vector3d(params.x_des_m, state.p_WB_W.y() - params.scale_m * ac(0),
                               state.p_WB_W.z() - params.scale_m * ac(1));
  sp.v_des_W.setZero();
  sp.a_des_W.setZero();
  sp.yaw_des = params.yaw_des_rad;
  return sp;
}

Eigen::Vector2d setpoint_to_action(const PositionSetpoint& setpoint, const physics::RigidBodyState& state,
                                   const PolicyActionParams& params) {
  return Eigen::Vector2d(state.p_WB_W.y() - setpoint.p_des_W.y(), state.p_WB_W.z() - setpoint.p_des_W.z()) /
         params.scale_m;
}

void validate(const PolicyActionParams& params) {
  std::ostringstream msg;
  if (!(params.scale_m > 0.0) || !std::isfinite(params.scale_m)) {
    msg << "policy action: scale_m must be finite and > 0 m, got " << params.scale_m;
  } else if (!std::isfinite(params.x_des_m)) {
    msg << "policy action: x_des_m must be finite, got " << params.x_des_m;
  } else if (!std::isfinite(params.yaw_des_rad)) {
    msg << "policy action: yaw_des_rad must be finite, got " << params.yaw_des_rad;
  } else {
    return;
  }
  throw std::invalid_argument(msg.str());
}

}  // namespace perch::control
