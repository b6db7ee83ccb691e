#pragma once
// PX4's multicopter controller cascade, as the stand-in vehicle `perch px4-sim` flies it
// (docs/px4.md): the structure of PX4 v1.15's mc_pos_control (PositionControl.cpp: P position →
// PID velocity → acceleration → thrust vector and attitude setpoint), mc_att_control
// (AttitudeControl.cpp: quaternion P with a reduced-attitude yaw weight → body-rate setpoint) and
// mc_rate_control (lib/rate_control: PID on body rates → normalized torque), followed by PX4's
// normalized control allocation (ControlAllocationPseudoInverse) onto the airframe's rotors.
// Default gains and limits are PX4 v1.15's parameter defaults (names in the comments; see
// https://docs.px4.io/v1.15/en/advanced_config/parameter_reference.html).
//
// Not perch's geometric controller (geometric_controller.h): the point of this class is that a
// policy trained on perch's controller meets the controller a real PX4 vehicle flies.
//
// Frames: PX4 computes in NED/FRD; this class computes the same laws in perch's ENU/FLU (W, B of
// design.md §2). Every gain is per axis and symmetric between the two conventions; the signs of the
// vertical axis are converted where PX4 writes them in NED (thrust "up" here is −thrust_z there).
//
// Simplifications, all documented in docs/px4.md: no EKF (the state is exact unless the caller
// feeds it a noisy one), the hover-thrust estimator is taken as converged (hover thrust = the
// nominal airframe's), velocity and gyro derivatives are low-passed finite differences, motor
// outputs are linear in thrust (PX4's THR_MDL_FAC = 0), and the allocator's desaturation is perch's
// airmode-like MotorAllocation instead of PX4's.

#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "control/geometric_controller.h"
#include "control/motor_allocation.h"
#include "physics/airframe.h"
#include "physics/rigid_body_state.h"

namespace perch::control {

/// PX4 parameters, in SI units (PX4 stores the angles in degrees: converted here). Defaults: PX4
/// v1.15 parameter defaults, except `hover_thrust` (see there).
struct Px4ControllerParams {
  // mc_pos_control
  double xy_p = 0.95;                  ///< MPC_XY_P, 1/s
  double z_p = 1.0;                    ///< MPC_Z_P, 1/s
  double xy_vel_p = 1.8;               ///< MPC_XY_VEL_P_ACC, 1/s
  double xy_vel_i = 0.4;               ///< MPC_XY_VEL_I_ACC, 1/s²
  double xy_vel_d = 0.2;               ///< MPC_XY_VEL_D_ACC, dimensionless
  double z_vel_p = 4.0;                ///< MPC_Z_VEL_P_ACC, 1/s
  double z_vel_i = 2.0;                ///< MPC_Z_VEL_I_ACC, 1/s²
  double z_vel_d = 0.0;                ///< MPC_Z_VEL_D_ACC, dimensionless
  double xy_vel_max_mps = 12.0;        ///< MPC_XY_VEL_MAX, m/s
  double z_vel_max_up_mps = 3.0;       ///< MPC_Z_VEL_MAX_UP, m/s
  double z_vel_max_dn_mps = 1.5;       ///< MPC_Z_VEL_MAX_DN, m/s
  double tilt_max_rad = 0.7853981634;  ///< MPC_TILTMAX_AIR 45°, rad
  double thr_min = 0.12;               ///< MPC_THR_MIN, normalized collective thrust
  double thr_max = 1.0;                ///< MPC_THR_MAX
  double thr_xy_margin = 0.3;          ///< MPC_THR_XY_MARG
  /// MPC_THR_HOVER as MPC_USE_HTE's estimator would converge to it: ≤ 0 means "the nominal
  /// airframe's m g / (N f_max)" (PX4's default 0.5 is the estimator's start value only).
  double hover_thrust = 0.0;
  double velocity_derivative_cutoff_hz = 5.0;  ///< MPC_VELD_LP, Hz (the D term's vel_dot filter)
  double position_loop_period_s = 0.01;        ///< mc_pos_control runs on each local position (100 Hz)

  // mc_att_control
  Eigen::Vector3d att_p = Eigen::Vector3d(6.5, 6.5, 2.8);  ///< MC_ROLL_P, MC_PITCH_P, MC_YAW_P, 1/s
  double yaw_weight = 0.4;                                 ///< MC_YAW_WEIGHT, [0, 1]
  /// MC_ROLLRATE_MAX 220°/s, MC_PITCHRATE_MAX 220°/s, MC_YAWRATE_MAX 200°/s, rad/s
  Eigen::Vector3d rate_max_radps = Eigen::Vector3d(3.8397243544, 3.8397243544, 3.4906585040);

  // mc_rate_control (normalized torque per rad/s; the K factor MC_*RATE_K multiplies P, I, D)
  Eigen::Vector3d rate_p = Eigen::Vector3d(0.15, 0.15, 0.2);      ///< MC_ROLLRATE_P, MC_PITCHRATE_P, MC_YAWRATE_P
  Eigen::Vector3d rate_i = Eigen::Vector3d(0.2, 0.2, 0.1);        ///< MC_*RATE_I
  Eigen::Vector3d rate_d = Eigen::Vector3d(0.003, 0.003, 0.0);    ///< MC_*RATE_D
  Eigen::Vector3d rate_k = Eigen::Vector3d(1.0, 1.0, 1.0);        ///< MC_*RATE_K
  Eigen::Vector3d rate_int_lim = Eigen::Vector3d(0.3, 0.3, 0.3);  ///< MC_RR_INT_LIM, MC_PR_INT_LIM, MC_YR_INT_LIM
  double gyro_derivative_cutoff_hz = 30.0;                        ///< IMU_DGYRO_CUTOFF, Hz

  /// Throws std::invalid_argument naming the first bad field and its value.
  void validate() const;
};

/// What one control step decided, for logs and tests.
struct Px4ControlOutput {
  RotorVector rotor_speed_radps;                                          ///< to the motors, rad/s, finite
  ControllerStatus status = ControllerStatus::kOk;                        ///< kSaturated when a limit acted
  Eigen::Vector3d velocity_setpoint_W = Eigen::Vector3d::Zero();          ///< after the velocity limits, m/s
  Eigen::Vector3d thrust_setpoint_W = Eigen::Vector3d::Zero();            ///< normalized thrust vector, W (ENU)
  Eigen::Quaterniond attitude_setpoint = Eigen::Quaterniond::Identity();  ///< q_des, body → W
  Eigen::Vector3d rate_setpoint_B = Eigen::Vector3d::Zero();              ///< body rates, FLU, rad/s
  Eigen::Vector3d torque_normalized_B = Eigen::Vector3d::Zero();          ///< rate controller output, FLU
  double thrust_normalized = 0.0;                                         ///< collective, [0, 1]
};

class Px4Controller {
 public:
  /// The airframe gives the allocation (rotor geometry, k_f, k_m, rotor range) and the nominal
  /// hover thrust. Throws std::invalid_argument on bad params or an airframe the allocation rejects.
  Px4Controller(const physics::Airframe& airframe, const Px4ControllerParams& params);

  /// One step of the cascade at the physics rate dt (the position loop runs every
  /// position_loop_period_s, the attitude and rate loops every call). The setpoint is PX4's
  /// trajectory setpoint in W: position, velocity and acceleration feed-forward (0 = none), yaw.
  /// Never throws; a non-finite state or setpoint (or one that overflows the loops) commands hover
  /// thrust with zero torque and resets the loops.
  [[nodiscard]] Px4ControlOutput update(const physics::RigidBodyState& state, const PositionSetpoint& setpoint,
                                        double dt);

  /// Clears integrators, filters and the loop phase (PX4 resets them on takeoff / mode change).
  void reset();

  [[nodiscard]] const Px4ControllerParams& params() const { return params_; }
  [[nodiscard]] double hover_thrust() const { return hover_thrust_; }
  /// Physical torque per unit normalized torque, N m (PX4's allocation normalization), per FLU axis.
  [[nodiscard]] const Eigen::Vector3d& torque_scale_Nm() const { return torque_scale_Nm_; }
  /// Collective thrust at normalized thrust 1, N (every rotor at its maximum).
  [[nodiscard]] double max_thrust_N() const { return max_thrust_N_; }

 private:
  void position_and_velocity_control(const physics::RigidBodyState& state, const PositionSetpoint& setpoint, double dt,
                                     bool& limited);
  void velocity_control(const physics::RigidBodyState& state, const PositionSetpoint& setpoint,
                        const Eigen::Vector3d& vel_sp, double dt, bool& limited);
  [[nodiscard]] Eigen::Vector3d rate_setpoint(const Eigen::Quaterniond& q, bool& limited) const;
  [[nodiscard]] Px4ControlOutput hover_output(ControllerStatus status) const;
  [[nodiscard]] Eigen::Vector3d rate_control(const Eigen::Vector3d& rate_sp, const Eigen::Vector3d& rate, double dt);

  Px4ControllerParams params_;
  MotorAllocation allocation_;
  double hover_thrust_ = 0.5;
  double max_thrust_N_ = 0.0;
  Eigen::Vector3d torque_scale_Nm_ = Eigen::Vector3d::Ones();

  // Loop state.
  double since_position_update_s_ = 0.0;
  bool initialized_ = false;
  Eigen::Vector3d vel_int_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d prev_velocity_W_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d vel_dot_W_ = Eigen::Vector3d::Zero();  ///< low-passed, m/s²
  Eigen::Vector3d prev_rate_B_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d rate_dot_B_ = Eigen::Vector3d::Zero();  ///< low-passed, rad/s²
  Eigen::Vector3d rate_int_ = Eigen::Vector3d::Zero();
  Px4ControlOutput last_;  ///< held between position updates (thrust vector, attitude setpoint)
};

}  // namespace perch::control
