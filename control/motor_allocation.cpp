#include "control/motor_allocation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <Eigen/LU>

namespace perch::control {

MotorAllocation::MotorAllocation(const MixerMatrix& mixer, double rotor_speed_min_radps, double rotor_speed_max_radps)
    : mixer_(mixer), w_min_(rotor_speed_min_radps), w_max_(rotor_speed_max_radps) {
  const auto n = mixer.cols();
  if (n < 4 || n > kMaxRotors) {
    throw std::invalid_argument("motor allocation: rotor count must be in [4, " + std::to_string(kMaxRotors) +
                                "], got " + std::to_string(n));
  }
  if (!mixer.allFinite()) throw std::invalid_argument("motor allocation: mixer has non-finite entries");
  if (!(w_min_ >= 0.0) || !(w_max_ > w_min_) || !std::isfinite(w_max_)) {
    std::ostringstream msg;
    msg << "motor allocation: rotor speed range must satisfy 0 <= min < max rad/s, got [" << w_min_ << ", " << w_max_
        << "]";
    throw std::invalid_argument(msg.str());
  }
  // Rows differ by orders of magnitude (k_f vs k_f L vs k_m): work with M = D M̃, D = row norms.
  Eigen::Matrix<double, 4, Eigen::Dynamic, 0, 4, kMaxRotors> scaled = mixer;
  Eigen::Vector4d row_norm;
  for (int r = 0; r < 4; ++r) {
    row_norm(r) = scaled.row(r).norm();
    if (row_norm(r) == 0.0)
      throw std::invalid_argument("motor allocation: mixer row " + std::to_string(r) + " is zero");
    scaled.row(r) /= row_norm(r);
  }
  const Eigen::FullPivLU<Eigen::Matrix<double, 4, Eigen::Dynamic, 0, 4, kMaxRotors>> lu(scaled);
  if (lu.rank() < 4) {
    throw std::invalid_argument("motor allocation: mixer must have rank 4, got rank " + std::to_string(lu.rank()));
  }
  // Exact inverse for a quadrotor, minimum-norm pseudo-inverse M̃ᵀ(M̃M̃ᵀ)⁻¹ otherwise; then D⁻¹.
  if (n == 4) {
    const Eigen::Matrix4d m4 = scaled;
    inverse_ = m4.fullPivLu().inverse();
  } else {
    const Eigen::Matrix4d gram = scaled * scaled.transpose();
    inverse_ = scaled.transpose() * gram.inverse();
  }
  inverse_ = inverse_ * row_norm.cwiseInverse().asDiagonal();
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!(inverse_(i, 0) > 0.0)) {
      std::ostringstream msg;
      msg << "motor allocation: rotor " << i << " gets collective coefficient " << inverse_(i, 0)
          << " (must be > 0: every rotor must push along +z_B)";
      throw std::invalid_argument(msg.str());
    }
  }
}

AllocationResult MotorAllocation::allocate(const BodyWrench& wrench_desired) const {
  const Eigen::Index n = mixer_.cols();
  const double lo = w_min_ * w_min_;
  const double hi = w_max_ * w_max_;
  AllocationResult out;
  if (!wrench_desired.allFinite()) {
    out.rotor_speed_sq = RotorVector::Constant(n, lo);
    out.rotor_speed_radps = RotorVector::Constant(n, w_min_);
    out.wrench_achieved = mixer_ * out.rotor_speed_sq;
    out.roll_pitch_scale = 0.0;
    out.yaw_scale = 0.0;
    out.saturated = true;
    return out;
  }

  // Split the exact inverse into its collective, roll/pitch and yaw parts (ω² space).
  const auto a_f = inverse_.col(0);
  const RotorVector u_rp = inverse_.col(1) * wrench_desired(1) + inverse_.col(2) * wrench_desired(2);
  const RotorVector u_yaw = inverse_.col(3) * wrench_desired(3);
  const double f_des = wrench_desired(0);

  // Unsaturated: the exact inverse, untouched.
  const RotorVector raw = inverse_sq(wrench_desired);
  out.saturated = (raw.array() < lo).any() || (raw.array() > hi).any();
  if (!out.saturated) {
    out.rotor_speed_sq = raw;
    out.rotor_speed_radps.resize(n);
    for (Eigen::Index i = 0; i < n; ++i) out.rotor_speed_radps(i) = std::sqrt(raw(i));
    out.wrench_achieved = mixer_ * raw;
    return out;
  }

  // 1. Roll/pitch: largest s ∈ [0, 1] for which some collective c fits every rotor,
  //    l̃_i ≤ s r̃_i + c ≤ h̃_j for all i, j  (tildes: divided by the collective coefficient a_f,i),
  //    i.e. s (r̃_j − r̃_i) ≤ h̃_j − l̃_i.
  double s = 1.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) {
      const double dr = u_rp(j) / a_f(j) - u_rp(i) / a_f(i);
      if (dr > 0.0) s = std::min(s, (hi / a_f(j) - lo / a_f(i)) / dr);
    }
  }
  s = std::max(s, 0.0);

  // 2. Collective: the requested F_u if it fits with the roll/pitch part, else the nearest that does.
  double c_lo = -std::numeric_limits<double>::infinity();
  double c_hi = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < n; ++i) {
    const double r = s * u_rp(i) / a_f(i);
    c_lo = std::max(c_lo, lo / a_f(i) - r);
    c_hi = std::min(c_hi, hi / a_f(i) - r);
  }
  const double c = c_lo <= c_hi ? std::clamp(f_des, c_lo, c_hi) : 0.5 * (c_lo + c_hi);
  RotorVector u = a_f * c + s * u_rp;

  // 3. Yaw: largest t ∈ [0, 1] that keeps every rotor in range without touching (1) and (2).
  double t = 1.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (u_yaw(i) > 0.0) t = std::min(t, (hi - u(i)) / u_yaw(i));
    if (u_yaw(i) < 0.0) t = std::min(t, (lo - u(i)) / u_yaw(i));
  }
  t = std::max(t, 0.0);
  u += t * u_yaw;

  // Round-off can leave u a few ulp outside the range: clamp, then take the root.
  out.rotor_speed_sq.resize(n);
  out.rotor_speed_radps.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    out.rotor_speed_sq(i) = std::clamp(u(i), lo, hi);
    out.rotor_speed_radps(i) = std::sqrt(out.rotor_speed_sq(i));
  }
  out.wrench_achieved = mixer_ * out.rotor_speed_sq;
  out.roll_pitch_scale = s;
  out.yaw_scale = t;
  out.collective_change_N = c - f_des;
  return out;
}

}  // namespace perch::control
