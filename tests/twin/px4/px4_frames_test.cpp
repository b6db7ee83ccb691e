// PX4 NED/FRD ↔ perch ENU/FLU (twin/px4/px4_frames.h): known vectors and attitudes, round trips to
// 1e-12, rotation matrices consistent with the quaternions, PX4's NaN conventions, timestamps.
#include "twin/px4/px4_frames.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace perch::twin::px4 {
namespace {

constexpr double kPi = std::numbers::pi;

Eigen::Quaterniond yaw_pitch_roll(double yaw, double pitch, double roll) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
}

// Same rotation (q and −q are one rotation).
void expect_same_rotation(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b, double tol) {
  EXPECT_NEAR(std::abs(a.coeffs().dot(b.coeffs())), 1.0, tol)
      << a.coeffs().transpose() << " vs " << b.coeffs().transpose();
  EXPECT_TRUE(a.toRotationMatrix().isApprox(b.toRotationMatrix(), tol)) << a.toRotationMatrix() << "\nvs\n"
                                                                        << b.toRotationMatrix();
}

TEST(Px4Frames, KnownVectors) {
  // Given unit vectors along north, east and down, when converted, then north = +y, east = +x, down = −z.
  EXPECT_EQ(ned_to_enu({1, 0, 0}), Eigen::Vector3d(0, 1, 0));
  EXPECT_EQ(ned_to_enu({0, 1, 0}), Eigen::Vector3d(1, 0, 0));
  EXPECT_EQ(ned_to_enu({0, 0, 1}), Eigen::Vector3d(0, 0, -1));
  EXPECT_EQ(enu_to_ned({0, 1, 0}), Eigen::Vector3d(1, 0, 0));
  EXPECT_EQ(enu_to_ned({3, -2, 5}), Eigen::Vector3d(-2, 3, -5));
  // Body: forward stays forward, right = −left, down = −up.
  EXPECT_EQ(frd_to_flu({1, 2, 3}), Eigen::Vector3d(1, -2, -3));
  EXPECT_EQ(flu_to_frd({1, -2, -3}), Eigen::Vector3d(1, 2, 3));
}

TEST(Px4Frames, FixedQuaternionsMatchTheirMatrices) {
  EXPECT_TRUE(q_ENU_NED().toRotationMatrix().isApprox(R_ENU_NED(), 1e-15));
  EXPECT_TRUE(q_FRD_FLU().toRotationMatrix().isApprox(R_FRD_FLU(), 1e-15));
  // Both are rotations by π: their own inverses; proper rotations (det +1).
  EXPECT_TRUE((R_ENU_NED() * R_ENU_NED()).isApprox(Eigen::Matrix3d::Identity(), 1e-15));
  EXPECT_NEAR(R_ENU_NED().determinant(), 1.0, 1e-15);
  EXPECT_NEAR(R_FRD_FLU().determinant(), 1.0, 1e-15);
  const Eigen::Vector3d v(0.3, -1.2, 2.5);
  EXPECT_TRUE((R_ENU_NED() * v).isApprox(ned_to_enu(v), 1e-15));
  EXPECT_TRUE((R_FRD_FLU() * v).isApprox(frd_to_flu(v), 1e-15));
}

TEST(Px4Frames, KnownAttitudes) {
  // Level, heading north in NED (PX4 identity) = heading north in ENU: yaw +90° about up.
  expect_same_rotation(ned_frd_to_enu_flu(Eigen::Quaterniond::Identity()), yaw_pitch_roll(kPi / 2, 0, 0), 1e-12);
  // Yaw 90° in NED = heading east = ENU yaw 0: the identity.
  expect_same_rotation(ned_frd_to_enu_flu(yaw_pitch_roll(kPi / 2, 0, 0)), Eigen::Quaterniond::Identity(), 1e-12);
  // Heading east, nose up 10° (PX4 pitch +10°): in ENU the nose points east and up.
  const Eigen::Quaterniond q = ned_frd_to_enu_flu(yaw_pitch_roll(kPi / 2, 10 * kPi / 180, 0));
  const Eigen::Vector3d nose_W = q * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(nose_W.x(), std::cos(10 * kPi / 180), 1e-12);
  EXPECT_NEAR(nose_W.y(), 0.0, 1e-12);
  EXPECT_NEAR(nose_W.z(), std::sin(10 * kPi / 180), 1e-12);
  // Right wing down (PX4 roll +20°, heading east): FLU's left axis tilts up, towards north.
  const Eigen::Vector3d left_W =
      ned_frd_to_enu_flu(yaw_pitch_roll(kPi / 2, 0, 20 * kPi / 180)) * Eigen::Vector3d::UnitY();
  EXPECT_NEAR(left_W.y(), std::cos(20 * kPi / 180), 1e-12);
  EXPECT_NEAR(left_W.z(), std::sin(20 * kPi / 180), 1e-12);
}

TEST(Px4Frames, QuaternionsAgreeWithTheMatrixChain) {
  for (int i = 0; i < 200; ++i) {
    const Eigen::Quaterniond q_NED_FRD = Eigen::Quaterniond::UnitRandom();
    const Eigen::Quaterniond q_ENU_FLU = ned_frd_to_enu_flu(q_NED_FRD);
    // R_ENU_FLU = R_ENU_NED · R_NED_FRD · R_FRD_FLU.
    const Eigen::Matrix3d R = R_ENU_NED() * q_NED_FRD.toRotationMatrix() * R_FRD_FLU();
    EXPECT_TRUE(q_ENU_FLU.toRotationMatrix().isApprox(R, 1e-12));
    EXPECT_GE(q_ENU_FLU.w(), 0.0);
    EXPECT_NEAR(q_ENU_FLU.norm(), 1.0, 1e-15);
    // A body vector mapped either way lands on the same world vector.
    const Eigen::Vector3d b_FRD = Eigen::Vector3d::Random();
    EXPECT_TRUE((q_ENU_FLU * frd_to_flu(b_FRD)).isApprox(ned_to_enu(q_NED_FRD * b_FRD), 1e-12));
  }
}

TEST(Px4Frames, RoundTripsTo1e12) {
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d v = Eigen::Vector3d::Random() * 100.0;
    EXPECT_TRUE((enu_to_ned(ned_to_enu(v)) - v).cwiseAbs().maxCoeff() <= 1e-12);
    EXPECT_TRUE((flu_to_frd(frd_to_flu(v)) - v).cwiseAbs().maxCoeff() <= 1e-12);
    Eigen::Quaterniond q = Eigen::Quaterniond::UnitRandom();
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    const Eigen::Quaterniond back = enu_flu_to_ned_frd(ned_frd_to_enu_flu(q));
    EXPECT_LE((back.coeffs() - q.coeffs()).cwiseAbs().maxCoeff(), 1e-12);
    const double yaw = (2.0 * (i / 500.0) - 1.0) * kPi * 0.999;
    EXPECT_NEAR(yaw_enu_to_ned(yaw_ned_to_enu(yaw)), yaw, 1e-12);
  }
}

TEST(Px4Frames, YawConvention) {
  EXPECT_NEAR(yaw_ned_to_enu(kPi / 2), 0.0, 1e-15);   // east
  EXPECT_NEAR(yaw_ned_to_enu(0.0), kPi / 2, 1e-15);   // north
  EXPECT_NEAR(yaw_ned_to_enu(kPi), -kPi / 2, 1e-15);  // south
  EXPECT_NEAR(yaw_ned_to_enu(-kPi / 2), kPi, 1e-15);  // west: wrapped to +π
  EXPECT_NEAR(wrap_pi(3 * kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_pi(-kPi), kPi, 1e-15);
  // The yaw of the ENU attitude is the converted NED yaw.
  for (double yaw_ned : {-2.5, -1.0, 0.0, 0.4, 1.57, 3.0}) {
    const Eigen::Quaterniond q = ned_frd_to_enu_flu(yaw_pitch_roll(yaw_ned, 0, 0));
    const Eigen::Vector3d nose = q * Eigen::Vector3d::UnitX();
    EXPECT_NEAR(std::atan2(nose.y(), nose.x()), yaw_ned_to_enu(yaw_ned), 1e-12) << yaw_ned;
  }
}

TEST(Px4Frames, AngularVelocityIsABodyVector) {
  // Given a drone turning right (FRD yaw rate +0.5 rad/s about down), then in FLU it turns about −up.
  const Eigen::Vector3d w_FLU = frd_to_flu({0.1, 0.2, 0.5});
  EXPECT_EQ(w_FLU, Eigen::Vector3d(0.1, -0.2, -0.5));
  // Consistent with the attitudes: integrate a small rotation both ways and compare.
  const Eigen::Quaterniond q0 = Eigen::Quaterniond::UnitRandom();
  const Eigen::Vector3d w_FRD(0.3, -0.7, 1.1);
  const double dt = 1e-3;
  const Eigen::Quaterniond q1_NED_FRD =
      q0 * Eigen::Quaterniond(Eigen::AngleAxisd(w_FRD.norm() * dt, w_FRD.normalized()));
  const Eigen::Vector3d w = frd_to_flu(w_FRD);
  const Eigen::Quaterniond q1_ENU_FLU =
      ned_frd_to_enu_flu(q0) * Eigen::Quaterniond(Eigen::AngleAxisd(w.norm() * dt, w.normalized()));
  expect_same_rotation(ned_frd_to_enu_flu(q1_NED_FRD), q1_ENU_FLU, 1e-12);
}

Px4Odometry hovering_east() {
  Px4Odometry o;
  o.pose_frame = kPoseFrameNed;
  o.velocity_frame = kVelocityFrameNed;
  o.position = {2.0, 1.0, -3.0};  // 2 m north, 1 m east, 3 m up
  const Eigen::Quaterniond q = yaw_pitch_roll(kPi / 2, 0, 0);
  o.q_wxyz = {q.w(), q.x(), q.y(), q.z()};
  o.velocity = {0.5, -0.25, 0.1};  // north, west, sinking
  o.angular_velocity = {0.01, 0.02, 0.3};
  return o;
}

TEST(Px4Frames, OdometryToWorld) {
  physics::RigidBodyState s;
  ASSERT_EQ(odometry_to_world(hovering_east(), WorldAlignment{}, s), "");
  EXPECT_TRUE(s.p_WB_W.isApprox(Eigen::Vector3d(1.0, 2.0, 3.0), 1e-15));
  EXPECT_TRUE(s.v_WB_W.isApprox(Eigen::Vector3d(-0.25, 0.5, -0.1), 1e-15));
  expect_same_rotation(s.q_WB, Eigen::Quaterniond::Identity(), 1e-12);
  EXPECT_TRUE(s.w_WB_B.isApprox(Eigen::Vector3d(0.01, -0.02, -0.3), 1e-15));

  // With an alignment: PX4's origin at (0, −2, 0) in W and W turned by 90°.
  WorldAlignment a;
  a.origin_W = {0.0, -2.0, 0.0};
  a.yaw_rad = kPi / 2;
  ASSERT_EQ(odometry_to_world(hovering_east(), a, s), "");
  // p_ENU = (1, 2, 3) → Rz(90°) → (−2, 1, 3) → + origin → (−2, −1, 3).
  EXPECT_TRUE(s.p_WB_W.isApprox(Eigen::Vector3d(-2.0, -1.0, 3.0), 1e-12));
  EXPECT_TRUE(s.v_WB_W.isApprox(Eigen::Vector3d(-0.5, -0.25, -0.1), 1e-12));
  expect_same_rotation(s.q_WB, yaw_pitch_roll(kPi / 2, 0, 0), 1e-12);

  // Body-FRD velocity is rotated with the sample's attitude: heading east, 1 m/s forward = east.
  Px4Odometry o = hovering_east();
  o.velocity_frame = kVelocityFrameBodyFrd;
  o.velocity = {1.0, 0.0, 0.0};
  ASSERT_EQ(odometry_to_world(o, WorldAlignment{}, s), "");
  EXPECT_TRUE(s.v_WB_W.isApprox(Eigen::Vector3d(1.0, 0.0, 0.0), 1e-12)) << s.v_WB_W.transpose();
}

TEST(Px4Frames, OdometryRejectsUnknownAndMalformedFields) {
  physics::RigidBodyState s;
  s.p_WB_W = {7, 7, 7};
  const auto reason = [&](auto mutate) {
    Px4Odometry o = hovering_east();
    mutate(o);
    return odometry_to_world(o, WorldAlignment{}, s);
  };
  const double nan = std::nan("");
  EXPECT_NE(reason([&](Px4Odometry& o) { o.position.x() = nan; }).find("position[0] is"), std::string::npos);
  EXPECT_NE(reason([&](Px4Odometry& o) { o.velocity.z() = nan; }).find("velocity[2] is"), std::string::npos);
  EXPECT_NE(reason([&](Px4Odometry& o) { o.angular_velocity.y() = nan; }).find("angular_velocity[1]"),
            std::string::npos);
  EXPECT_NE(reason([&](Px4Odometry& o) { o.q_wxyz[0] = nan; }).find("attitude unknown"), std::string::npos);
  EXPECT_NE(reason([&](Px4Odometry& o) { o.q_wxyz.setZero(); }).find("q has norm 0"), std::string::npos);
  EXPECT_NE(reason([&](Px4Odometry& o) { o.q_wxyz = {2, 0, 0, 0}; }).find("q has norm 2"), std::string::npos);
  EXPECT_NE(reason([&](Px4Odometry& o) { o.pose_frame = 2; }).find("pose_frame is 2"), std::string::npos);
  EXPECT_NE(reason([&](Px4Odometry& o) { o.velocity_frame = 0; }).find("velocity_frame is 0"), std::string::npos);
  // A rejected sample leaves the output untouched.
  EXPECT_EQ(s.p_WB_W, Eigen::Vector3d(7, 7, 7));
  // A float-precision quaternion (|‖q‖ − 1| ~ 1e-7) is accepted and renormalized.
  EXPECT_EQ(reason([&](Px4Odometry& o) { o.q_wxyz *= 1.0 + 3e-7; }), "");
  EXPECT_NEAR(s.q_WB.norm(), 1.0, 1e-15);
}

TEST(Px4Frames, SetpointToNedWithUnsetFields) {
  WorldAlignment a;
  a.origin_W = {0.0, -2.0, 0.0};
  const Px4TrajectorySetpoint sp = world_to_trajectory_setpoint({0.5, -2.0, 3.0}, {0.0, 0.25, -0.5}, 0.0, a);
  // p_ENU = (0.5, 0, 3): north 0, east 0.5, down −3.
  EXPECT_EQ(sp.position, Eigen::Vector3f(0.0f, 0.5f, -3.0f));
  EXPECT_EQ(sp.velocity, Eigen::Vector3f(0.25f, 0.0f, 0.5f));
  EXPECT_NEAR(sp.yaw, kPi / 2, 1e-6);  // ENU yaw 0 (east) = NED yaw 90°
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(std::isnan(sp.acceleration[i]));
    EXPECT_TRUE(std::isnan(sp.jerk[i]));
  }
  EXPECT_TRUE(std::isnan(sp.yawspeed));
  EXPECT_THROW((void)world_to_trajectory_setpoint({std::nan(""), 0, 0}, {0, 0, 0}, 0.0, a), std::invalid_argument);
}

TEST(Px4Frames, OdometryAndSetpointAreInverse) {
  // Flying to where the drone is gives PX4 the drone's own NED position and yaw back, for any alignment.
  WorldAlignment a;
  a.origin_W = {1.5, -2.0, 0.25};
  a.yaw_rad = -0.7;
  Px4Odometry o = hovering_east();
  const Eigen::Quaterniond q = yaw_pitch_roll(0.9, 0, 0);
  o.q_wxyz = {q.w(), q.x(), q.y(), q.z()};
  physics::RigidBodyState s;
  ASSERT_EQ(odometry_to_world(o, a, s), "");
  const Eigen::Vector3d nose = s.q_WB * Eigen::Vector3d::UnitX();
  const Px4TrajectorySetpoint sp = world_to_trajectory_setpoint(s.p_WB_W, s.v_WB_W, std::atan2(nose.y(), nose.x()), a);
  EXPECT_LE((sp.position.cast<double>() - o.position).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LE((sp.velocity.cast<double>() - o.velocity).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_NEAR(sp.yaw, 0.9, 1e-6);
}

// Given a state in W and an alignment, when px4-sim publishes it as PX4 odometry and the bridge
// reads it back, then the state round-trips (1e-12), and a trajectory setpoint does the same
// through world_to_trajectory_setpoint / trajectory_setpoint_to_world (float precision), with
// NaN feed-forward read as zero and a NaN position refused.
TEST(Px4Frames, VehicleSideRoundTrips) {
  WorldAlignment a;
  a.origin_W = Eigen::Vector3d(0.5, -2.0, 0.1);
  a.yaw_rad = -2.2;
  physics::RigidBodyState s;
  s.p_WB_W = Eigen::Vector3d(1.0, 2.0, 3.0);
  s.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, -0.4, 1.0).normalized()));
  s.v_WB_W = Eigen::Vector3d(-0.3, 0.8, 0.2);
  s.w_WB_B = Eigen::Vector3d(0.1, -0.5, 0.9);
  const Px4Odometry o = world_to_odometry(s, a, 1234);
  EXPECT_EQ(o.timestamp_sample_us, 1234u);
  physics::RigidBodyState back;
  ASSERT_EQ(odometry_to_world(o, a, back), "");
  EXPECT_LE((back.p_WB_W - s.p_WB_W).norm(), 1e-12);
  EXPECT_LE((back.v_WB_W - s.v_WB_W).norm(), 1e-12);
  EXPECT_LE((back.w_WB_B - s.w_WB_B).norm(), 1e-12);
  EXPECT_LE(back.q_WB.angularDistance(s.q_WB), 1e-12);

  Px4TrajectorySetpoint sp = world_to_trajectory_setpoint(s.p_WB_W, s.v_WB_W, 2.9, a);
  WorldSetpoint w;
  ASSERT_EQ(trajectory_setpoint_to_world(sp, a, w), "");
  EXPECT_LE((w.p_W - s.p_WB_W).norm(), 1e-5);
  EXPECT_LE((w.v_W - s.v_WB_W).norm(), 1e-5);
  EXPECT_LE(w.a_W.norm(), 1e-12);  // NaN acceleration: no feed-forward
  EXPECT_NEAR(wrap_pi(w.yaw_W - 2.9), 0.0, 1e-5);
  sp.position.y() = kUnset;
  EXPECT_NE(trajectory_setpoint_to_world(sp, a, w).find("position"), std::string::npos);
}

TEST(Px4Frames, AlignmentValidation) {
  WorldAlignment a;
  a.yaw_rad = 4.0;
  EXPECT_THROW(a.validate(), std::invalid_argument);
  a.yaw_rad = 0.0;
  a.origin_W.x() = std::nan("");
  EXPECT_THROW(a.validate(), std::invalid_argument);
  a.origin_W.x() = 0.0;
  EXPECT_NO_THROW(a.validate());
}

TEST(Px4Frames, Timestamps) {
  const auto t = std::chrono::system_clock::time_point(std::chrono::microseconds(1'700'000'000'123'456LL));
  EXPECT_EQ(to_timestamp_us(t), 1'700'000'000'123'456ULL);
  EXPECT_DOUBLE_EQ(seconds_between(1'000'000, 3'500'000), 2.5);
  EXPECT_DOUBLE_EQ(seconds_between(3'500'000, 1'000'000), -2.5);
}

}  // namespace
}  // namespace perch::twin::px4
