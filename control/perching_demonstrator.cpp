#include "control/perching_demonstrator.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/LU>

#include "physics/rotor_model.h"

namespace perch::control {
namespace {

// Row of d^k/dτ^k [1, τ, …, τ^7] at τ.
Eigen::Matrix<double, 1, 8> derivative_row(double tau, int k) {
  Eigen::Matrix<double, 1, 8> row = Eigen::Matrix<double, 1, 8>::Zero();
  for (int i = k; i < 8; ++i) {
    double c = 1.0;
    for (int j = 0; j < k; ++j) c *= i - j;
    row[i] = c * std::pow(tau, i - k);
  }
  return row;
}

}  // namespace

void PerchingDemonstratorParams::validate() const {
  const auto fail = [](const char* field, double v, const char* rule) {
    throw std::invalid_argument(std::string("perching demonstrator: ") + field + " " + rule + ", got " +
                                std::to_string(v));
  };
  if (!(duration_s > 0.0) || !std::isfinite(duration_s)) fail("duration_s", duration_s, "must be > 0");
  if (!(braking_thrust_ratio > 1.0) || !std::isfinite(braking_thrust_ratio)) {
    fail("braking_thrust_ratio", braking_thrust_ratio, "must be > 1");
  }
  if (!(lead_s >= 0.0) || !std::isfinite(lead_s)) fail("lead_s", lead_s, "must be >= 0");
  if (!(position_gain >= 1.0) || !std::isfinite(position_gain)) fail("position_gain", position_gain, "must be >= 1");
  if (!(velocity_gain >= 1.0) || !std::isfinite(velocity_gain)) fail("velocity_gain", velocity_gain, "must be >= 1");
}

namespace {

// PX4's position loop as eq. 1.16 gains (see the header): y from MPC_XY_*, z from MPC_Z_*.
GeometricControllerParams px4_equivalent_gains(const Px4ControllerParams& px4, double mass_kg) {
  px4.validate();
  GeometricControllerParams g;
  // The velocity D term acts on the measured acceleration, a = K_vel e_v − K_d a: a = K_vel e_v / (1 + K_d).
  const double xy = mass_kg / (1.0 + px4.xy_vel_d);
  const double z = mass_kg / (1.0 + px4.z_vel_d);
  g.k_p_Npm = Eigen::Vector3d(xy * px4.xy_vel_p * px4.xy_p, xy * px4.xy_vel_p * px4.xy_p, z * px4.z_vel_p * px4.z_p);
  g.k_v_Nspm = Eigen::Vector3d(xy * px4.xy_vel_p, xy * px4.xy_vel_p, z * px4.z_vel_p);
  return g;
}

}  // namespace

PerchingDemonstrator::PerchingDemonstrator(const PerchingDemonstratorParams& params,
                                           const GeometricControllerParams& gains, double mass_kg,
                                           const PolicyActionParams& action)
    : params_(params),
      k_p_(gains.k_p_Npm.y(), gains.k_p_Npm.z()),
      k_v_(gains.k_v_Nspm.y(), gains.k_v_Nspm.z()),
      mass_kg_(mass_kg),
      action_(action) {
  params_.validate();
  validate(action_);
  if (!(mass_kg > 0.0)) throw std::invalid_argument("perching demonstrator: mass_kg must be > 0");
}

PerchingDemonstrator::PerchingDemonstrator(const PerchingDemonstratorParams& params, const Px4ControllerParams& px4,
                                           double mass_kg, const PolicyActionParams& action)
    : PerchingDemonstrator(params, px4_equivalent_gains(px4, mass_kg), mass_kg, action) {}

void PerchingDemonstrator::reset(const Eigen::Vector3d& p_start_W, const Eigen::Vector3d& p_goal_W,
                                 const Eigen::Vector3d& n_goal_W) {
  const double g = physics::kGravityMps2;
  const Eigen::Vector2d n = Eigen::Vector2d(n_goal_W.y(), n_goal_W.z()).normalized();
  // a_b = c g n − g e_z: thrust c m g along n at the goal, a_b · n = (c − cos θ) g > 0.
  a_b_ = params_.braking_thrust_ratio * g * n - Eigen::Vector2d(0.0, g);
  p_goal_ = Eigen::Vector2d(p_goal_W.y(), p_goal_W.z());
  const Eigen::Vector2d p0(p_start_W.y(), p_start_W.z());
  // Boundary conditions in τ = t / T: derivatives scale by T^k.
  const double T = params_.duration_s;
  Eigen::Matrix<double, 8, 8> A;
  for (int k = 0; k < 4; ++k) {
    A.row(k) = derivative_row(0.0, k);
    A.row(4 + k) = derivative_row(1.0, k);
  }
  const Eigen::PartialPivLU<Eigen::Matrix<double, 8, 8>> lu(A);
  for (int axis = 0; axis < 2; ++axis) {
    Eigen::Matrix<double, 8, 1> b = Eigen::Matrix<double, 8, 1>::Zero();
    b[0] = p0[axis];
    b[4] = p_goal_[axis];
    b[6] = a_b_[axis] * T * T;
    coeff_.row(axis) = lu.solve(b).transpose();
  }
}

ReferencePoint PerchingDemonstrator::reference(double t_s) const {
  const double T = params_.duration_s;
  ReferencePoint r;
  if (t_s >= T) {
    const double dt = t_s - T;
    r.p = p_goal_ + 0.5 * a_b_ * dt * dt;
    r.v = a_b_ * dt;
    r.a = a_b_;
    return r;
  }
  const double tau = std::max(0.0, t_s) / T;
  for (int axis = 0; axis < 2; ++axis) {
    r.p[axis] = derivative_row(tau, 0).dot(coeff_.row(axis));
    r.v[axis] = derivative_row(tau, 1).dot(coeff_.row(axis)) / T;
    r.a[axis] = derivative_row(tau, 2).dot(coeff_.row(axis)) / (T * T);
  }
  return r;
}

Eigen::Vector2d PerchingDemonstrator::act(const physics::RigidBodyState& state, double t_s) const {
  const ReferencePoint r = reference(t_s);
  const Eigen::Vector2d a_ff = reference(t_s + params_.lead_s).a;
  const Eigen::Vector2d p(state.p_WB_W.y(), state.p_WB_W.z());
  const Eigen::Vector2d v(state.v_WB_W.y(), state.v_WB_W.z());
  const double gp = params_.position_gain, gv = params_.velocity_gain;
  const Eigen::Vector2d e =
      gp * (p - r.p) - (k_v_.cwiseProduct(gv * r.v - (gv - 1.0) * v) + mass_kg_ * a_ff).cwiseQuotient(k_p_);
  return clip_action(e / action_.scale_m);
}

}  // namespace perch::control
