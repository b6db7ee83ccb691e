// Tests of physics/dynamics_params: seeded draws, ranges, the nominal μ, and apply().
#include "physics/dynamics_params.h"

#include <random>

#include <gtest/gtest.h>

namespace perch::physics {
namespace {

TEST(DrawDynamics, SameSeedSameMuDifferentSeedDifferentMu) {
  const RandomizationRanges ranges;
  std::mt19937_64 a(7), b(7), c(8);
  const std::vector<double> mu_a = draw_dynamics(ranges, a).to_vector();
  EXPECT_EQ(mu_a, draw_dynamics(ranges, b).to_vector());
  EXPECT_NE(mu_a, draw_dynamics(ranges, c).to_vector());
}

TEST(DrawDynamics, DrawsStayInsideTheirRanges) {
  const RandomizationRanges r;
  std::mt19937_64 rng(1);
  for (int i = 0; i < 1000; ++i) {
    const DynamicsParams mu = draw_dynamics(r, rng);
    EXPECT_GE(mu.mass_scale, r.mass_scale.lo);
    EXPECT_LE(mu.mass_scale, r.mass_scale.hi);
    EXPECT_GE(mu.inertia_scale.minCoeff(), r.inertia_scale.lo);
    EXPECT_LE(mu.inertia_scale.maxCoeff(), r.inertia_scale.hi);
    EXPECT_GE(mu.motor_time_constant_s, r.motor_time_constant_s.lo);
    EXPECT_LE(mu.motor_time_constant_s, r.motor_time_constant_s.hi);
    EXPECT_GE(mu.latency_steps, r.latency_steps_min);
    EXPECT_LE(mu.latency_steps, r.latency_steps_max);
    EXPECT_GE(mu.friction_scale, r.friction_scale.lo);
    EXPECT_LE(mu.friction_scale, r.friction_scale.hi);
  }
}

TEST(DrawDynamics, NoneGivesTheNominalMuAndConsumesNoRandomness) {
  std::mt19937_64 rng(3), untouched(3);
  const DynamicsParams mu = draw_dynamics(RandomizationRanges::none(), rng);
  EXPECT_EQ(mu.to_vector(), DynamicsParams{}.to_vector());
  EXPECT_EQ(rng(), untouched());
}

TEST(DrawDynamics, InvertedRangeIsRejectedByName) {
  RandomizationRanges r;
  r.drag_scale = {1.5, 0.5};
  std::mt19937_64 rng(1);
  try {
    (void)draw_dynamics(r, rng);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("drag_scale"), std::string::npos) << e.what();
  }
}

TEST(DynamicsParams, NamesMatchTheVector) {
  EXPECT_EQ(DynamicsParams::names().size(), DynamicsParams{}.to_vector().size());
}

TEST(Apply, ScalesTheAirframe) {
  const Airframe nominal = load_airframe_by_name("x500");
  DynamicsParams mu;
  mu.mass_scale = 1.1;
  mu.inertia_scale = Eigen::Vector3d(0.9, 1.0, 1.2);
  mu.thrust_coefficient_scale = 0.95;
  mu.moment_coefficient_scale = 1.05;
  mu.drag_scale = 2.0;
  mu.motor_time_constant_s = 0.03;
  mu.friction_scale = 0.7;
  const Airframe a = apply(nominal, mu);
  EXPECT_DOUBLE_EQ(a.mass_kg, nominal.mass_kg * 1.1);
  EXPECT_DOUBLE_EQ(a.inertia_diag_kgm2.x(), nominal.inertia_diag_kgm2.x() * 0.9);
  EXPECT_DOUBLE_EQ(a.inertia_diag_kgm2.z(), nominal.inertia_diag_kgm2.z() * 1.2);
  EXPECT_DOUBLE_EQ(a.thrust_coefficient, nominal.thrust_coefficient * 0.95);
  EXPECT_DOUBLE_EQ(a.moment_coefficient, nominal.moment_coefficient * 1.05);
  EXPECT_DOUBLE_EQ(a.drag_area_m2.z(), nominal.drag_area_m2.z() * 2.0);
  EXPECT_DOUBLE_EQ(a.motor_time_constant_s, 0.03);
  EXPECT_DOUBLE_EQ(a.contact_friction, nominal.contact_friction * 0.7);
  EXPECT_DOUBLE_EQ(apply(nominal, DynamicsParams{}).motor_time_constant_s, nominal.motor_time_constant_s);
}

TEST(Apply, RejectsANegativeFrictionScaleByName) {
  DynamicsParams mu;
  mu.friction_scale = -0.1;
  try {
    (void)apply(load_airframe_by_name("x500"), mu);
    FAIL() << "a negative friction scale was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("friction_scale"), std::string::npos) << e.what();
  }
}

TEST(Apply, RejectsNonPositiveMassScale) {
  DynamicsParams mu;
  mu.mass_scale = 0.0;
  EXPECT_THROW((void)apply(load_airframe_by_name("x500"), mu), std::invalid_argument);
}

}  // namespace
}  // namespace perch::physics

namespace perch::physics {
namespace {

// from_vector inverts to_vector exactly (the order of names()); a wrong size is refused.
TEST(DynamicsParamsVector, FromVectorInvertsToVector) {
  DynamicsParams mu;
  mu.mass_scale = 1.07;
  mu.inertia_scale = Eigen::Vector3d(0.9, 1.1, 1.05);
  mu.thrust_coefficient_scale = 0.95;
  mu.moment_coefficient_scale = 1.02;
  mu.drag_scale = 1.3;
  mu.motor_time_constant_s = 0.02;
  mu.position_noise_std_m = 0.01;
  mu.velocity_noise_std_mps = 0.02;
  mu.attitude_noise_std_rad = 0.003;
  mu.rate_noise_std_radps = 0.04;
  mu.latency_steps = 3;
  mu.friction_scale = 0.8;
  const std::vector<double> v = mu.to_vector();
  const Eigen::VectorXd ev = Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
  EXPECT_EQ(DynamicsParams::from_vector(ev).to_vector(), v);
  EXPECT_THROW(DynamicsParams::from_vector(ev.head(5)), std::invalid_argument);
}

}  // namespace
}  // namespace perch::physics
