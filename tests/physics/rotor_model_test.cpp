// Tests of physics/rotor_model: the generalized mixer against eq. 1.1, the wrench, limits and lag.
#include "physics/rotor_model.h"

#include <cmath>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "physics/airframe.h"

namespace perch::physics {
namespace {

// Given the thesis' layout (rotor 1 on +x, 2 on +y, 3 on −x, 4 on −y; 1 and 3 with +k_m),
// the generalized mixer must reproduce eq. 1.1 entry by entry.
TEST(MixerMatrix, ReproducesEquation1_1ForThePlusLayout) {
  Airframe a;
  const double L = 0.2, k_f = 2e-6, k_m = 3e-8;
  a.thrust_coefficient = k_f;
  a.moment_coefficient = k_m;
  a.rotors = {{Eigen::Vector3d(L, 0, 0), 1},
              {Eigen::Vector3d(0, L, 0), -1},
              {Eigen::Vector3d(-L, 0, 0), 1},
              {Eigen::Vector3d(0, -L, 0), -1}};
  Eigen::Matrix4d expected;
  expected << k_f, k_f, k_f, k_f, 0, k_f * L, 0, -k_f * L, -k_f * L, 0, k_f * L, 0, k_m, -k_m, k_m, -k_m;
  const MixerMatrix m = mixer_matrix(a);
  ASSERT_EQ(m.cols(), 4);
  EXPECT_LT((m - expected).cwiseAbs().maxCoeff(), 1e-20);
}

// The control engineer inverts the mixer: ω² = M⁻¹ w must give back w for the shipped airframes.
TEST(MixerMatrix, RoundTripThroughTheInverseForShippedAirframes) {
  for (const char* name : {"x500", "crazyflie2"}) {
    const Airframe a = load_airframe_by_name(name);
    const MixerMatrix m = mixer_matrix(a);
    ASSERT_EQ(m.cols(), 4) << name;
    const Eigen::Matrix4d m4 = m;
    const double w_hover = hover_rotor_speed_radps(a);
    Eigen::VectorXd omega(4);
    omega << w_hover * 1.05, w_hover * 0.97, w_hover * 1.01, w_hover * 0.93;
    const Eigen::Vector4d wrench = body_wrench(m, omega);
    const Eigen::Vector4d omega_sq = m4.fullPivLu().solve(wrench);
    EXPECT_LT((omega_sq - omega.array().square().matrix()).norm() / omega.squaredNorm(), 1e-12) << name;
  }
}

TEST(BodyWrench, HoverSpeedsGiveWeightAndNoMoment) {
  const Airframe a = load_airframe_by_name("x500");
  const Eigen::VectorXd omega = Eigen::VectorXd::Constant(4, hover_rotor_speed_radps(a));
  const Eigen::Vector4d w = body_wrench(mixer_matrix(a), omega);
  EXPECT_NEAR(w[0], a.mass_kg * kGravityMps2, 1e-9);
  EXPECT_NEAR(w.tail<3>().norm(), 0.0, 1e-12);
}

// A yaw command (cw pair faster) gives a pure +z moment for the x500's spin layout.
TEST(BodyWrench, FasterClockwisePairYawsPositive) {
  const Airframe a = load_airframe_by_name("x500");
  const double w0 = hover_rotor_speed_radps(a);
  Eigen::VectorXd omega(4);
  omega << w0, w0, w0 * 1.1, w0 * 1.1;  // rotors 2 and 3 spin cw: reaction moment +z_B
  const Eigen::Vector4d w = body_wrench(mixer_matrix(a), omega);
  EXPECT_GT(w[3], 0.0);
  EXPECT_NEAR(w[1], 0.0, 1e-12);
  EXPECT_NEAR(w[2], 0.0, 1e-12);
}

TEST(ClampRotorSpeeds, ClampsToTheAirframeRange) {
  const Airframe a = load_airframe_by_name("x500");
  Eigen::VectorXd omega(4);
  omega << -5.0, 500.0, 1200.0, 1000.0;
  clamp_rotor_speeds(a, omega);
  EXPECT_EQ(omega[0], a.rotor_speed_min_radps);
  EXPECT_EQ(omega[1], 500.0);
  EXPECT_EQ(omega[2], a.rotor_speed_max_radps);
  EXPECT_EQ(omega[3], 1000.0);
}

// The exact discretization reaches 1 − e^(−1) of a step after one time constant, for any dt.
TEST(MotorLag, FirstOrderResponseAfterOneTimeConstant) {
  const double tau = 0.0125, dt = 0.002;
  Eigen::VectorXd omega = Eigen::VectorXd::Zero(4);
  const Eigen::VectorXd cmd = Eigen::VectorXd::Constant(4, 800.0);
  const int steps = 25;  // 25 × 2 ms = 4 τ
  for (int i = 0; i < steps; ++i) motor_lag_step(cmd, tau, dt, omega);
  EXPECT_NEAR(omega[0], 800.0 * (1.0 - std::exp(-steps * dt / tau)), 1e-9);
  motor_lag_step(cmd, 0.0, dt, omega);
  EXPECT_EQ(omega[0], 800.0);
}

}  // namespace
}  // namespace perch::physics
