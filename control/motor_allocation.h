#pragma once
// Motor allocation: the inverse of the mixer of eq. 1.1 (generalized to N rotors), from the
// desired wrench [F_u, τx, τy, τz] to squared rotor speeds ω², clamped to the rotor range with a
// fixed priority when the request cannot be met (thesis §1.1.3, last paragraph).
//
// The mixer is linear in ω², so the inverse is exact — no linearization about hover is needed
// (the thesis inverts "the linearization of (1.1) about ω_i = sqrt(F_u / 4k_f)"; in ω² the model
// is already linear and that linearization is the identity).
//
// Saturation priority (documented contract, tested in tests/control/motor_allocation_test.cpp):
//   1. roll/pitch torque: kept in full if ANY collective thrust makes it fit the rotor range;
//      otherwise scaled down uniformly (same direction, smaller magnitude) to the largest fit;
//   2. collective thrust F_u: kept if it fits with (1); otherwise moved to the nearest value that
//      fits (raised near idle, lowered near full throttle — PX4 "airmode"-like behaviour);
//   3. yaw torque: added last, scaled down uniformly to what (1)+(2) leave room for; collective
//      is never changed to make room for yaw.

#include <Eigen/Core>

namespace perch::control {

/// Most rotors any airframe may have; rotor vectors are fixed-capacity, so allocation never
/// touches the heap inside the step loop.
inline constexpr int kMaxRotors = 8;
using RotorVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxRotors, 1>;
using MixerMatrix = Eigen::Matrix<double, 4, Eigen::Dynamic, 0, 4, kMaxRotors>;
/// Wrench in body frame: [F_u (N), τx (N m), τy (N m), τz (N m)] (eq. 1.1 left-hand side).
using BodyWrench = Eigen::Vector4d;

struct AllocationResult {
  RotorVector rotor_speed_radps;     ///< commanded ω_i, rad/s, within [ω_min, ω_max]
  RotorVector rotor_speed_sq;        ///< ω_i², (rad/s)²
  BodyWrench wrench_achieved;        ///< mixer · ω²: what the rotors produce, [N, N m, N m, N m]
  double roll_pitch_scale = 1.0;     ///< factor applied to (τx, τy), [0, 1]; 1 = in full
  double yaw_scale = 1.0;            ///< factor applied to τz, [0, 1]; 1 = in full
  double collective_change_N = 0.0;  ///< F_u achieved − requested (before yaw), N
  bool saturated = false;            ///< true when the raw inverse left the rotor range
};

class MotorAllocation {
 public:
  /// mixer: 4×N map from ω² to [F_u, τx, τy, τz] (eq. 1.1; physics::mixer_matrix builds it from
  /// the airframe). Rotor speed range in rad/s, 0 ≤ min < max. Throws std::invalid_argument with
  /// the offending value if N is outside [4, kMaxRotors], the mixer is not of full row rank, the
  /// range is invalid, or a rotor does not contribute positive thrust to the collective column of
  /// the inverse (every rotor must push along +z_B).
  MotorAllocation(const MixerMatrix& mixer, double rotor_speed_min_radps, double rotor_speed_max_radps);

  /// Rotor speeds for a desired wrench, with the priority above. Non-finite input → idle rotors
  /// and saturated = true (never NaN out). Allocation-free.
  [[nodiscard]] AllocationResult allocate(const BodyWrench& wrench_desired) const;

  /// The unclamped exact inverse: ω² = M⁻¹ w (pseudo-inverse M⁺ = Mᵀ(MMᵀ)⁻¹ for N ≠ 4).
  [[nodiscard]] RotorVector inverse_sq(const BodyWrench& wrench) const { return inverse_ * wrench; }

  [[nodiscard]] const MixerMatrix& mixer() const { return mixer_; }
  [[nodiscard]] int rotor_count() const { return static_cast<int>(mixer_.cols()); }
  [[nodiscard]] double rotor_speed_min_radps() const { return w_min_; }
  [[nodiscard]] double rotor_speed_max_radps() const { return w_max_; }

 private:
  MixerMatrix mixer_;
  Eigen::Matrix<double, Eigen::Dynamic, 4, 0, kMaxRotors, 4> inverse_;  ///< N×4, M⁻¹ or M⁺
  double w_min_;
  double w_max_;
};

}  // namespace perch::control
