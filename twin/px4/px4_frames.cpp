#include "twin/px4/px4_frames.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace perch::twin::px4 {

namespace {

constexpr double kPi = std::numbers::pi;

// Rotation by `yaw` about +z (W's and ENU's up axis).
Eigen::Quaterniond q_z(double yaw) { return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())); }

// The same rotation with w ≥ 0, normalized (q and −q are one rotation; one sign reads better).
Eigen::Quaterniond canonical(Eigen::Quaterniond q) {
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  return q;
}

std::string vector_reason(const char* field, const Eigen::Vector3d& v) {
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(v[i])) {
      return std::string(field) + "[" + std::to_string(i) + "] is " + std::to_string(v[i]) + " (unknown)";
    }
  }
  return "";
}

}  // namespace

Eigen::Matrix3d R_ENU_NED() {
  Eigen::Matrix3d R;
  R << 0, 1, 0,  //
      1, 0, 0,   //
      0, 0, -1;
  return R;
}

Eigen::Matrix3d R_FRD_FLU() { return Eigen::Vector3d(1, -1, -1).asDiagonal(); }

// π about (x + y)/√2: w = cos(π/2) = 0, (x, y, z) = sin(π/2)·axis.
Eigen::Quaterniond q_ENU_NED() { return Eigen::Quaterniond(0.0, std::sqrt(0.5), std::sqrt(0.5), 0.0); }

// π about the forward axis.
Eigen::Quaterniond q_FRD_FLU() { return Eigen::Quaterniond(0.0, 1.0, 0.0, 0.0); }

Eigen::Vector3d ned_to_enu(const Eigen::Vector3d& v) { return {v.y(), v.x(), -v.z()}; }
Eigen::Vector3d enu_to_ned(const Eigen::Vector3d& v) { return {v.y(), v.x(), -v.z()}; }
Eigen::Vector3d frd_to_flu(const Eigen::Vector3d& v) { return {v.x(), -v.y(), -v.z()}; }
Eigen::Vector3d flu_to_frd(const Eigen::Vector3d& v) { return {v.x(), -v.y(), -v.z()}; }

// q_ENU_FLU = q_ENU_NED ⊗ q_NED_FRD ⊗ q_FRD_FLU (header).
Eigen::Quaterniond ned_frd_to_enu_flu(const Eigen::Quaterniond& q_NED_FRD) {
  return canonical(q_ENU_NED() * q_NED_FRD * q_FRD_FLU());
}

// q_NED_FRD = q_NED_ENU ⊗ q_ENU_FLU ⊗ q_FLU_FRD, with q_NED_ENU = q_ENU_NED⁻¹ and q_FLU_FRD = q_FRD_FLU⁻¹.
Eigen::Quaterniond enu_flu_to_ned_frd(const Eigen::Quaterniond& q_ENU_FLU) {
  return canonical(q_ENU_NED().conjugate() * q_ENU_FLU * q_FRD_FLU().conjugate());
}

double wrap_pi(double a) {
  a = std::remainder(a, 2.0 * kPi);  // [−π, π]
  return a <= -kPi ? a + 2.0 * kPi : a;
}

double yaw_ned_to_enu(double yaw_NED) { return wrap_pi(kPi / 2.0 - yaw_NED); }
double yaw_enu_to_ned(double yaw_ENU) { return wrap_pi(kPi / 2.0 - yaw_ENU); }

void WorldAlignment::validate() const {
  if (!origin_W.allFinite()) {
    throw std::invalid_argument("px4 alignment: origin must be finite, got " + std::to_string(origin_W.x()) + "," +
                                std::to_string(origin_W.y()) + "," + std::to_string(origin_W.z()));
  }
  if (!std::isfinite(yaw_rad) || std::abs(yaw_rad) > kPi) {
    throw std::invalid_argument("px4 alignment: yaw must be in [-pi, pi] rad, got " + std::to_string(yaw_rad));
  }
}

std::string odometry_to_world(const Px4Odometry& o, const WorldAlignment& a, physics::RigidBodyState& out) {
  if (o.pose_frame != kPoseFrameNed) {
    return "pose_frame is " + std::to_string(o.pose_frame) + ", the bridge needs 1 (NED)";
  }
  if (o.velocity_frame != kVelocityFrameNed && o.velocity_frame != kVelocityFrameBodyFrd) {
    return "velocity_frame is " + std::to_string(o.velocity_frame) + ", the bridge needs 1 (NED) or 3 (body FRD)";
  }
  for (const std::string& r : {vector_reason("position", o.position), vector_reason("velocity", o.velocity),
                               vector_reason("angular_velocity", o.angular_velocity)}) {
    if (!r.empty()) return r;
  }
  if (!o.q_wxyz.allFinite()) return "q is not finite (attitude unknown)";
  const double norm = o.q_wxyz.norm();
  if (!(std::abs(norm - 1.0) <= kQuaternionNormTolerance)) {
    return "q has norm " + std::to_string(norm) + ", not 1";
  }
  const Eigen::Quaterniond q_NED_FRD =
      Eigen::Quaterniond(o.q_wxyz[0], o.q_wxyz[1], o.q_wxyz[2], o.q_wxyz[3]).normalized();
  // Body-FRD velocity → NED with this sample's attitude.
  const Eigen::Vector3d v_NED =
      o.velocity_frame == kVelocityFrameNed ? o.velocity : Eigen::Vector3d(q_NED_FRD * o.velocity);
  const Eigen::Quaterniond q_W_ENU = q_z(a.yaw_rad);
  out.p_WB_W = a.origin_W + q_W_ENU * ned_to_enu(o.position);
  out.v_WB_W = q_W_ENU * ned_to_enu(v_NED);
  out.q_WB = canonical(q_W_ENU * ned_frd_to_enu_flu(q_NED_FRD));
  out.w_WB_B = frd_to_flu(o.angular_velocity);
  return "";
}

Px4TrajectorySetpoint world_to_trajectory_setpoint(const Eigen::Vector3d& p_des_W, const Eigen::Vector3d& v_des_W,
                                                   double yaw_des_W, const WorldAlignment& a) {
  if (!p_des_W.allFinite() || !v_des_W.allFinite() || !std::isfinite(yaw_des_W)) {
    throw std::invalid_argument("px4 setpoint: non-finite position, velocity or yaw");
  }
  // Inverse of the alignment: p_ENU = Rz(−yaw)(p_W − origin_W), v_ENU = Rz(−yaw) v_W, yaw_ENU = yaw_W − yaw.
  const Eigen::Quaterniond q_ENU_W = q_z(-a.yaw_rad);
  Px4TrajectorySetpoint sp;
  sp.position = enu_to_ned(q_ENU_W * (p_des_W - a.origin_W)).cast<float>();
  sp.velocity = enu_to_ned(q_ENU_W * v_des_W).cast<float>();
  sp.yaw = static_cast<float>(yaw_enu_to_ned(yaw_des_W - a.yaw_rad));
  return sp;
}

Px4Odometry world_to_odometry(const physics::RigidBodyState& s, const WorldAlignment& a, std::uint64_t t_us) {
  const Eigen::Quaterniond q_ENU_W = q_z(-a.yaw_rad);
  Px4Odometry o;
  o.timestamp_sample_us = t_us;
  o.pose_frame = kPoseFrameNed;
  o.position = enu_to_ned(q_ENU_W * (s.p_WB_W - a.origin_W));
  const Eigen::Quaterniond q = enu_flu_to_ned_frd(q_ENU_W * s.q_WB.normalized());
  o.q_wxyz = Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
  o.velocity_frame = kVelocityFrameNed;
  o.velocity = enu_to_ned(q_ENU_W * s.v_WB_W);
  o.angular_velocity = flu_to_frd(s.w_WB_B);
  return o;
}

std::string trajectory_setpoint_to_world(const Px4TrajectorySetpoint& sp, const WorldAlignment& a, WorldSetpoint& out) {
  if (!sp.position.allFinite()) return "position is not finite (px4-sim flies position control only)";
  if (!std::isfinite(sp.yaw)) return "yaw is not finite (px4-sim needs a heading)";
  const Eigen::Quaterniond q_W_ENU = q_z(a.yaw_rad);
  const auto or_zero = [](const Eigen::Vector3f& v) {
    return v.allFinite() ? Eigen::Vector3d(v.cast<double>()) : Eigen::Vector3d::Zero();
  };
  out.p_W = a.origin_W + q_W_ENU * ned_to_enu(sp.position.cast<double>());
  out.v_W = q_W_ENU * ned_to_enu(or_zero(sp.velocity));
  out.a_W = q_W_ENU * ned_to_enu(or_zero(sp.acceleration));
  out.yaw_W = wrap_pi(yaw_ned_to_enu(static_cast<double>(sp.yaw)) + a.yaw_rad);
  return "";
}

std::uint64_t to_timestamp_us(std::chrono::system_clock::time_point t) {
  const auto us = std::chrono::duration_cast<std::chrono::microseconds>(t.time_since_epoch()).count();
  return us < 0 ? 0 : static_cast<std::uint64_t>(us);
}

double seconds_between(std::uint64_t t0_us, std::uint64_t t_us) {
  return t_us >= t0_us ? static_cast<double>(t_us - t0_us) * 1e-6 : -static_cast<double>(t0_us - t_us) * 1e-6;
}

}  // namespace perch::twin::px4
