#pragma once
// The nonlinear (geometric) PD controller of thesis §1.1.3, eq. 1.14–1.20, after Lee, Leok and
// McClamroch (thesis ref. [35]): position/velocity errors → desired force (gravity and drag
// compensated) → collective thrust along z_B and a desired attitude → attitude and rate errors →
// body torques → rotor speeds by the exact inverse of the mixer (motor_allocation.h).
//
// Plain class, no middleware (style.md §2): parameters in, state in, rotor speeds and a status out.

#include <filesystem>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "control/motor_allocation.h"
#include "physics/airframe.h"
#include "physics/rigid_body_state.h"
#include "physics/rotor_model.h"

namespace perch::control {

/// Gains (diagonal, per world axis for position, per body axis for attitude) and limits.
/// Loaded from control/gains/<airframe>.toml; the defaults here are placeholders that
/// validate() accepts, not tuned values for any airframe.
struct GeometricControllerParams {
  Eigen::Vector3d k_p_Npm = Eigen::Vector3d::Ones();      ///< K_p (eq. 1.16), N/m, > 0
  Eigen::Vector3d k_v_Nspm = Eigen::Vector3d::Ones();     ///< K_v (eq. 1.16), N s/m, > 0
  Eigen::Vector3d k_r_Nmprad = Eigen::Vector3d::Ones();   ///< K_r (eq. 1.20), N m/rad, > 0
  Eigen::Vector3d k_w_Nmsprad = Eigen::Vector3d::Ones();  ///< K_ω (eq. 1.20), N m s/rad, > 0

  /// Largest angle between the desired force and +z_W, rad, in (0, π/2). Bounds how hard the
  /// policy can tilt the drone through its position error.
  double max_tilt_rad = 0.6;
  /// Position error is clipped per axis to ±this before eq. 1.16, m, > 0. Keeps a 10 m error
  /// from commanding a 10 m-sized force (the tilt limit would flatten it anyway).
  double max_position_error_m = 2.0;
  /// Velocity error clipped per axis to ±this, m/s, > 0.
  double max_velocity_error_mps = 5.0;
  /// Floor on the vertical component of the desired force, as a fraction of m g, [0, 1).
  /// Keeps the force direction well defined (z_des never points down) while descending.
  double min_vertical_force_ratio = 0.2;
  /// ω_des from the discrete derivative of R_des (eq. 1.19) is clipped to this norm, rad/s, > 0:
  /// a setpoint jump makes R_des jump, and its one-step derivative would be a torque impulse.
  double max_desired_rate_radps = 4.0;
  /// Compensate the quadratic drag of eq. 1.4–1.5 in eq. 1.16 (with the airframe's nominal drag).
  bool drag_compensation = true;
  /// Attitude error of eq. 1.20. false: eq. 1.18, e_R = ½ (R_desᵀ R − Rᵀ R_des)^∨, whose size is
  /// sin θ for a rotation error θ: it vanishes again toward θ = π, so a drone tumbled near
  /// upside down gets almost no restoring torque and hangs there, thrustless (eq. 1.17 clamps at 0).
  /// true: e_R / cos(θ/2) (size 2 sin(θ/2), growing up to θ = π; cf. the error function
  /// Ψ = 2 − √(1 + tr(R_desᵀ R)) of Lee, Leok, McClamroch, arXiv:1109.4457, scaled ×2 so that it
  /// equals eq. 1.18 to first order and the same gains apply). Off by default: the policies were
  /// trained with eq. 1.18; the twin's safe state (safe_descent.h) turns it on.
  bool large_angle_attitude_error = false;

  /// Throws std::invalid_argument naming the first bad field and its value.
  void validate(const std::string& where) const;
};

/// Loads gains from a TOML file (format: control/gains/x500.toml). Throws std::runtime_error
/// naming the file, the field and the bad value.
[[nodiscard]] GeometricControllerParams load_controller_params(const std::filesystem::path& file);
/// Loads control/gains/<airframe_name>.toml from the source tree.
[[nodiscard]] GeometricControllerParams load_controller_params_by_name(const std::string& airframe_name);

/// Reference in position form: what the policy participant sends over DDS.
struct PositionSetpoint {
  Eigen::Vector3d p_des_W = Eigen::Vector3d::Zero();  ///< r_des, m
  Eigen::Vector3d v_des_W = Eigen::Vector3d::Zero();  ///< ṙ_des, m/s
  Eigen::Vector3d a_des_W = Eigen::Vector3d::Zero();  ///< r̈_des (feed-forward, eq. 1.16), m/s²
  double yaw_des = 0.0;                               ///< heading of x_B about +z_W, rad
};

/// Reference in error form (eq. 1.14–1.15): what the learning action of §6.1.3 defines directly.
struct ErrorSetpoint {
  Eigen::Vector3d e_p_W = Eigen::Vector3d::Zero();    ///< e_p = r − r_des, m
  Eigen::Vector3d e_v_W = Eigen::Vector3d::Zero();    ///< e_v = ṙ − ṙ_des, m/s
  Eigen::Vector3d a_des_W = Eigen::Vector3d::Zero();  ///< r̈_des, m/s²
  double yaw_des = 0.0;                               ///< rad
};

/// Position form → error form at the given state (eq. 1.14–1.15).
[[nodiscard]] ErrorSetpoint to_error_form(const physics::RigidBodyState& state, const PositionSetpoint& sp);

enum class ControllerStatus {
  kOk,               ///< nominal
  kSaturated,        ///< rotor limits or the tilt limit changed the command (still safe)
  kInvalidSetpoint,  ///< non-finite setpoint: rejected, the last valid one is flown instead
  kInvalidState,     ///< non-finite state or dt ≤ 0: hover-thrust rotor speeds, no feedback
};
[[nodiscard]] const char* to_string(ControllerStatus status);

struct ControlOutput {
  RotorVector rotor_speed_radps;  ///< to the motors, rad/s, always finite
  ControllerStatus status = ControllerStatus::kOk;
  Eigen::Vector3d f_des_W = Eigen::Vector3d::Zero();    ///< desired force after limits, N
  double thrust_N = 0.0;                                ///< F_u requested (eq. 1.17), N
  Eigen::Vector3d tau_B = Eigen::Vector3d::Zero();      ///< τ requested (eq. 1.20), N m
  Eigen::Matrix3d R_des = Eigen::Matrix3d::Identity();  ///< desired attitude, body→world
  Eigen::Vector3d e_R = Eigen::Vector3d::Zero();        ///< eq. 1.18, rad
  Eigen::Vector3d e_w_B = Eigen::Vector3d::Zero();      ///< eq. 1.19, rad/s
  AllocationResult allocation;                          ///< what the rotors actually do
};

class GeometricController {
 public:
  /// Nominal model from the airframe (mass, drag, physics::mixer_matrix, rotor range; gravity
  /// physics::kGravityMps2); throws
  /// std::invalid_argument on bad params or an airframe the allocation rejects.
  GeometricController(const physics::Airframe& airframe, const GeometricControllerParams& params);

  /// One control step with a position-form reference (eq. 1.14–1.20). dt: time since the last
  /// call, s (used for ω_des, eq. 1.19). Never throws; never returns NaN rotor speeds.
  [[nodiscard]] ControlOutput update(const physics::RigidBodyState& state, const PositionSetpoint& setpoint, double dt);
  /// Same with an error-form reference.
  [[nodiscard]] ControlOutput update(const physics::RigidBodyState& state, const ErrorSetpoint& setpoint, double dt);

  /// Forget R_des history (ω_des restarts at 0) and the last valid setpoint.
  void reset();

  [[nodiscard]] const GeometricControllerParams& params() const { return params_; }
  [[nodiscard]] const MotorAllocation& allocation() const { return allocation_; }
  [[nodiscard]] double mass_kg() const { return mass_kg_; }
  /// Rotor speeds that produce m g with zero torque (the safe output for kInvalidState).
  [[nodiscard]] const RotorVector& hover_rotor_speed_radps() const { return hover_; }

 private:
  ControlOutput compute(const physics::RigidBodyState& state, const ErrorSetpoint& e, double dt,
                        ControllerStatus status_in);
  // eq. 1.14–1.16 with the error clips and the force limits; `limited` is set when one acted.
  [[nodiscard]] Eigen::Vector3d desired_force(const physics::RigidBodyState& state, const ErrorSetpoint& e,
                                              bool& limited) const;
  // eq. 1.19: ω_des from the discrete derivative of R_des (in the desired frame), clipped.
  [[nodiscard]] Eigen::Vector3d desired_rate(const Eigen::Matrix3d& R_des, double dt);
  ControlOutput hover_output(ControllerStatus status) const;
  ControlOutput fly_last_valid(const physics::RigidBodyState& state, double dt);

  GeometricControllerParams params_;
  MotorAllocation allocation_;
  physics::Airframe nominal_;  ///< the controller's model: nominal mass and drag
  double mass_kg_;
  RotorVector hover_;

  // State (reset()): previous R_des for eq. 1.19, last valid references.
  bool has_prev_R_des_ = false;
  Eigen::Matrix3d prev_R_des_ = Eigen::Matrix3d::Identity();
  // Last valid reference in position form (an error-form reference is stored as p − e_p,
  // v − e_v), flown when a non-finite one arrives; the current position if none yet.
  bool has_last_valid_ = false;
  PositionSetpoint last_valid_;
};

}  // namespace perch::control
