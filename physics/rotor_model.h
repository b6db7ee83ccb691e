#pragma once
// Rotor model (thesis §1.1.2): the mixer of eq. 1.1 generalized to any rotor layout, the body
// wrench it produces, rotor-speed limits and the optional first-order motor lag.

#include <Eigen/Core>

#include "physics/airframe.h"

namespace perch::physics {

/// Maps squared rotor speeds (one column per rotor, (rad/s)²) to the body wrench
/// [F_u (N), τx, τy, τz (N m)] in B.
using MixerMatrix = Eigen::Matrix<double, 4, Eigen::Dynamic>;

/// eq. 1.1 generalized: column i = [k_f, (p_i × k_f ẑ)_x, (p_i × k_f ẑ)_y, yaw_sign_i k_m].
/// For rotors 1..4 at (L,0), (0,L), (−L,0), (0,−L) with yaw signs (+,−,+,−) this is exactly eq. 1.1.
[[nodiscard]] MixerMatrix mixer_matrix(const Airframe& airframe);

/// eq. 1.1: [F_u, τ_B] = M ω². Allocation-free for any rotor count.
[[nodiscard]] Eigen::Vector4d body_wrench(const MixerMatrix& mixer, const Eigen::VectorXd& rotor_speed_radps);

/// Clamps each rotor speed to [rotor_speed_min_radps, rotor_speed_max_radps], in place.
void clamp_rotor_speeds(const Airframe& airframe, Eigen::VectorXd& rotor_speed_radps);

/// First-order motor lag τ ω̇ = ω_cmd − ω, advanced by dt with the exact discretization
/// ω ← ω + (1 − e^(−dt/τ)) (ω_cmd − ω). τ = 0 means instantaneous (ω ← ω_cmd), as in thesis §1.1.1.
void motor_lag_step(const Eigen::VectorXd& rotor_speed_cmd_radps, double motor_time_constant_s, double dt_s,
                    Eigen::VectorXd& rotor_speed_radps);

/// The equal rotor speed at which the total thrust equals `thrust_n` (N): sqrt(F / (n k_f)).
[[nodiscard]] double equal_rotor_speed_for_thrust(const Airframe& airframe, double thrust_n);

/// The equal rotor speed that hovers: thrust = m g.
[[nodiscard]] double hover_rotor_speed_radps(const Airframe& airframe);

/// Standard gravity, m/s² (ISO 80000-3). The twin's gravity is −g ẑ_W (eq. 1.3).
inline constexpr double kGravityMps2 = 9.80665;

}  // namespace perch::physics
