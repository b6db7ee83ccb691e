#include "control/demonstrator.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace perch::control {

void DemonstratorParams::validate() const {
  std::ostringstream msg;
  if (!(gain > 0.0 && std::isfinite(gain))) {
    msg << "demonstrator: gain must be finite and > 0, got " << gain;
  } else if (!(waypoint_reached_m > 0.0)) {
    msg << "demonstrator: waypoint_reached_m must be > 0 m, got " << waypoint_reached_m;
  } else if (!(waypoint_dy_lo_m <= waypoint_dy_hi_m)) {
    msg << "demonstrator: waypoint_dy_lo_m must be <= waypoint_dy_hi_m, got " << waypoint_dy_lo_m << " > "
        << waypoint_dy_hi_m;
  } else if (!(waypoint_dz_lo_m <= waypoint_dz_hi_m)) {
    msg << "demonstrator: waypoint_dz_lo_m must be <= waypoint_dz_hi_m, got " << waypoint_dz_lo_m << " > "
        << waypoint_dz_hi_m;
  } else {
    return;
  }
  throw std::invalid_argument(msg.str());
}

Demonstrator::Demonstrator(const DemonstratorParams& params, const PolicyActionParams& action)
    : params_(params), action_(action) {
  params_.validate();
  validate(action_);
}

void Demonstrator::reset(const Eigen::Vector3d& p_goal_W, std::mt19937_64& rng) {
  index_ = 0;
  if (params_.kind == DemonstratorParams::Kind::kDirect) {
    targets_[0] = p_goal_W;
    count_ = 1;
    return;
  }
  // Fixed draw order: y, then z.
  std::uniform_real_distribution<double> dy(params_.waypoint_dy_lo_m, params_.waypoint_dy_hi_m);
  std::uniform_real_distribution<double> dz(params_.waypoint_dz_lo_m, params_.waypoint_dz_hi_m);
  const double oy = dy(rng);
  const double oz = dz(rng);
  targets_[0] = p_goal_W + Eigen::Vector3d(0.0, oy, oz);
  targets_[1] = p_goal_W;
  count_ = 2;
}

Eigen::Vector2d Demonstrator::act(const physics::RigidBodyState& state) {
  if (index_ < count_ - 1 && (state.p_WB_W - target()).norm() < params_.waypoint_reached_m) ++index_;
  // Saturated proportional: e_p = s a = gain (p − target), clipped to |a| ≤ 1.
  const Eigen::Vector3d d = state.p_WB_W - target();
  return clip_action(Eigen::Vector2d(d.y(), d.z()) * (params_.gain / action_.scale_m));
}

PolicyFn Demonstrator::as_policy() {
  return [this](const physics::RigidBodyState& state, double) { return act(state); };
}

}  // namespace perch::control
