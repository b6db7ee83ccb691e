#pragma once
// Frame conventions between PX4 and perch, and the checks on PX4's data (DDS-free: plain Eigen in
// and out, unit-tested in tests/twin/px4/px4_frames_test.cpp; the DDS glue is twin/px4/px4_bridge.cpp).
//
// PX4 (local frame):  L = NED (x north, y east, z down);  body F = FRD (x forward, y right, z down).
// perch (design.md §2): world W (x east, y north, z up, ENU) and body B = FLU (x forward, y left, z up).
//
// Fixed rotations (both are rotations by π, so each is its own inverse):
//   R_ENU_NED = [0 1 0; 1 0 0; 0 0 −1]   (swap north/east, flip down):  q = [0, √½, √½, 0]
//   R_FRD_FLU = diag(1, −1, −1)          (π about the forward axis):    q = [0, 1, 0, 0]
// so that
//   v_ENU = R_ENU_NED v_NED = (v_e, v_n, −v_d)        v_FLU = R_FLU_FRD v_FRD = (x, −y, −z)
//   R_ENU_FLU = R_ENU_NED · R_NED_FRD · R_FRD_FLU     q_ENU_FLU = q_ENU_NED ⊗ q_NED_FRD ⊗ q_FRD_FLU
//   yaw_ENU = π/2 − yaw_NED   (PX4's yaw: from north towards east about +z_down; perch's: from
//                              east towards north about +z_up)
// Angular velocity is a body vector: ω_FLU = R_FLU_FRD ω_FRD.
//
// perch's world need not coincide with PX4's local frame: WorldAlignment places it,
//   p_W = origin_W + Rz(yaw) p_ENU,   v_W = Rz(yaw) v_ENU,   q_WB = q_z(yaw) ⊗ q_ENU_FLU,
//   yaw_W = yaw_ENU + yaw
// origin_W is where PX4's local origin lies in perch's world; yaw rotates ENU coordinates into W
// coordinates (W's +x axis points along east turned by −yaw about up, so with yaw = 0 W is ENU).
// docs/px4.md shows how to align a real scene with perch's camera pole at y_W = −2.
//
// PX4's "unset" convention: NaN (odometry: a NaN field is unknown, q[0] NaN means no attitude;
// setpoints: a NaN field is not controlled). Timestamps are integer microseconds.

#include <chrono>
#include <cstdint>
#include <limits>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "physics/rigid_body_state.h"

namespace perch::twin::px4 {

/// PX4's marker for "unknown" (odometry) and "do not control" (setpoints).
inline constexpr float kUnset = std::numeric_limits<float>::quiet_NaN();

// --- Fixed frame changes ------------------------------------------------------------------------

/// R_ENU_NED (= R_NED_ENU): a local-frame vector from NED to ENU or back.
[[nodiscard]] Eigen::Matrix3d R_ENU_NED();
/// R_FRD_FLU (= R_FLU_FRD): a body vector from FRD to FLU or back.
[[nodiscard]] Eigen::Matrix3d R_FRD_FLU();
[[nodiscard]] Eigen::Quaterniond q_ENU_NED();
[[nodiscard]] Eigen::Quaterniond q_FRD_FLU();

/// (n, e, d) → (e, n, −d).
[[nodiscard]] Eigen::Vector3d ned_to_enu(const Eigen::Vector3d& v_NED);
/// (e, n, u) → (n, e, −u).
[[nodiscard]] Eigen::Vector3d enu_to_ned(const Eigen::Vector3d& v_ENU);
/// (x, y, z)_FRD → (x, −y, −z)_FLU.
[[nodiscard]] Eigen::Vector3d frd_to_flu(const Eigen::Vector3d& v_FRD);
[[nodiscard]] Eigen::Vector3d flu_to_frd(const Eigen::Vector3d& v_FLU);

/// q_NED_FRD (PX4's attitude) → q_ENU_FLU, normalized, with w ≥ 0.
[[nodiscard]] Eigen::Quaterniond ned_frd_to_enu_flu(const Eigen::Quaterniond& q_NED_FRD);
/// q_ENU_FLU → q_NED_FRD, normalized, with w ≥ 0.
[[nodiscard]] Eigen::Quaterniond enu_flu_to_ned_frd(const Eigen::Quaterniond& q_ENU_FLU);

/// Wraps an angle to (−π, π].
[[nodiscard]] double wrap_pi(double angle_rad);
/// yaw_ENU = π/2 − yaw_NED, wrapped to (−π, π].
[[nodiscard]] double yaw_ned_to_enu(double yaw_NED_rad);
[[nodiscard]] double yaw_enu_to_ned(double yaw_ENU_rad);

// --- perch's world in PX4's local frame ---------------------------------------------------------

struct WorldAlignment {
  Eigen::Vector3d origin_W = Eigen::Vector3d::Zero();  ///< PX4's local origin in perch's world W, m
  double yaw_rad = 0.0;  ///< Rz(yaw) turns ENU axes onto W's axes (0: W is ENU), rad, |yaw| ≤ π

  /// Throws std::invalid_argument naming the bad value.
  void validate() const;
};

// --- Odometry → perch body state ----------------------------------------------------------------

/// The fields of px4_msgs VehicleOdometry_ the conversion uses (floats widened to double).
struct Px4Odometry {
  std::uint64_t timestamp_sample_us = 0;                       ///< when the estimate is valid, µs
  std::uint8_t pose_frame = 0;                                 ///< VehicleOdometry_Constants::POSE_FRAME_*
  Eigen::Vector3d position = Eigen::Vector3d::Zero();          ///< m, in pose_frame
  Eigen::Vector4d q_wxyz = Eigen::Vector4d(1, 0, 0, 0);        ///< body FRD → pose_frame, [w, x, y, z]
  std::uint8_t velocity_frame = 0;                             ///< VehicleOdometry_Constants::VELOCITY_FRAME_*
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();          ///< m/s, in velocity_frame
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  ///< rad/s, body FRD
};

inline constexpr std::uint8_t kPoseFrameNed = 1;
inline constexpr std::uint8_t kVelocityFrameNed = 1;
inline constexpr std::uint8_t kVelocityFrameBodyFrd = 3;

/// A quaternion further than this from unit norm is rejected (PX4 sends normalized float
/// quaternions, |‖q‖ − 1| ~ 1e-7); closer ones are renormalized.
inline constexpr double kQuaternionNormTolerance = 1e-3;

/// Converts PX4 odometry into perch's body state in W (frames above). Returns "" on success, or
/// why the sample cannot be used (then `out` is untouched): a NaN (unknown) position, attitude,
/// velocity or angular velocity, a quaternion that is zero or not near unit norm, a pose frame other
/// than NED or a velocity frame other than NED / body FRD (body-FRD velocity is rotated into NED
/// with the sample's own attitude).
[[nodiscard]] std::string odometry_to_world(const Px4Odometry& odometry, const WorldAlignment& alignment,
                                            physics::RigidBodyState& out);

// --- perch position setpoint → PX4 trajectory setpoint ------------------------------------------

/// The fields of px4_msgs TrajectorySetpoint_ (NED), NaN where not controlled.
struct Px4TrajectorySetpoint {
  Eigen::Vector3f position = Eigen::Vector3f::Constant(kUnset);      ///< m, NED
  Eigen::Vector3f velocity = Eigen::Vector3f::Constant(kUnset);      ///< m/s, NED (feed-forward)
  Eigen::Vector3f acceleration = Eigen::Vector3f::Constant(kUnset);  ///< m/s², NED
  Eigen::Vector3f jerk = Eigen::Vector3f::Constant(kUnset);          ///< m/s³, NED
  float yaw = kUnset;                                                ///< rad, NED
  float yawspeed = kUnset;                                           ///< rad/s, NED
};

/// perch's setpoint (design.md §4: p_des, v_des and yaw in W) as PX4's: position, velocity
/// (PX4 uses it as feed-forward) and yaw in NED; acceleration, jerk and yaw speed unset (NaN), so
/// PX4's own position controller closes the loop. Throws std::invalid_argument on a non-finite input
/// (the bridge checks every setpoint before, twin/dds/dds_convert.h).
[[nodiscard]] Px4TrajectorySetpoint world_to_trajectory_setpoint(const Eigen::Vector3d& p_des_W,
                                                                 const Eigen::Vector3d& v_des_W, double yaw_des_W_rad,
                                                                 const WorldAlignment& alignment);

// --- The vehicle's side (px4-sim) ----------------------------------------------------------------

/// The inverse of odometry_to_world, what a PX4 vehicle publishes (px4-sim): perch's state in W →
/// pose and velocity in PX4's local NED frame (pose_frame 1, velocity_frame 1), q body FRD → NED,
/// angular velocity in FRD (the caller fills the message's other fields).
[[nodiscard]] Px4Odometry world_to_odometry(const physics::RigidBodyState& state, const WorldAlignment& alignment,
                                            std::uint64_t timestamp_sample_us);

/// A trajectory setpoint as a vehicle reads it, in perch's world W.
struct WorldSetpoint {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  ///< m
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();  ///< feed-forward, m/s (NaN in the message: 0)
  Eigen::Vector3d a_W = Eigen::Vector3d::Zero();  ///< feed-forward, m/s² (NaN in the message: 0)
  double yaw_W = 0.0;                             ///< rad
};
/// NED trajectory setpoint → W (the inverse of world_to_trajectory_setpoint). px4-sim flies
/// position control: a NaN position or yaw component is refused (returns why; "" when converted).
[[nodiscard]] std::string trajectory_setpoint_to_world(const Px4TrajectorySetpoint& setpoint,
                                                       const WorldAlignment& alignment, WorldSetpoint& out);

// --- Timestamps ---------------------------------------------------------------------------------

/// µs since the UNIX epoch of `t`: the time base of DDS-side PX4 timestamps (the Micro XRCE-DDS
/// agent's clock, which PX4 maps to its own with time sync, like ROS 2 nodes do).
[[nodiscard]] std::uint64_t to_timestamp_us(std::chrono::system_clock::time_point t);
/// (t_us − t0_us) in seconds, negative when t_us < t0_us.
[[nodiscard]] double seconds_between(std::uint64_t t0_us, std::uint64_t t_us);

}  // namespace perch::twin::px4
