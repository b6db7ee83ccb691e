// Motor allocation: the exact inverse of eq. 1.1, clamping and the saturation priority.
#include "control/motor_allocation.h"

#include <cmath>

#include <gtest/gtest.h>

#include "physics/airframe.h"
#include "physics/rotor_model.h"

namespace perch::control {
namespace {

MotorAllocation allocation_for(const physics::Airframe& a) {
  return MotorAllocation(physics::mixer_matrix(a), a.rotor_speed_min_radps, a.rotor_speed_max_radps);
}

// Relative wrench error, each component against the magnitude that component can reach.
double wrench_error(const BodyWrench& a, const BodyWrench& b, const BodyWrench& scale) {
  return ((a - b).cwiseAbs().array() / scale.array()).maxCoeff();
}

// Largest |F|, |τx|, |τy|, |τz| the rotors can produce: the scale of the grid and of the errors.
BodyWrench wrench_scale(const MotorAllocation& alloc) {
  const double hi = alloc.rotor_speed_max_radps() * alloc.rotor_speed_max_radps();
  return (alloc.mixer().cwiseAbs() * RotorVector::Constant(alloc.rotor_count(), hi));
}

class AllocationGrid : public ::testing::TestWithParam<const char*> {};

// Given a wrench grid spanning the full range of each component (21⁴ = 194 481 wrenches),
// when the exact inverse lies inside the rotor range, then allocation is unsaturated and the
// mixer gives the wrench back to 1e-12; when it does not, allocation says saturated and stays in range.
TEST_P(AllocationGrid, RoundTripIsExactWhenUnsaturated) {
  const physics::Airframe airframe = physics::load_airframe_by_name(GetParam());
  const MotorAllocation alloc = allocation_for(airframe);
  const BodyWrench scale = wrench_scale(alloc);
  const double lo = airframe.rotor_speed_min_radps * airframe.rotor_speed_min_radps;
  const double hi = airframe.rotor_speed_max_radps * airframe.rotor_speed_max_radps;
  const Eigen::MatrixXd mixer = physics::mixer_matrix(airframe);
  constexpr int kN = 21;
  int unsaturated = 0;
  int saturated = 0;
  for (int i = 0; i < kN; ++i) {
    for (int j = 0; j < kN; ++j) {
      for (int k = 0; k < kN; ++k) {
        for (int l = 0; l < kN; ++l) {
          const BodyWrench w(scale(0) * i / (kN - 1.0), scale(1) * (2.0 * j / (kN - 1.0) - 1.0) * 0.5,
                             scale(2) * (2.0 * k / (kN - 1.0) - 1.0) * 0.5,
                             scale(3) * (2.0 * l / (kN - 1.0) - 1.0) * 0.5);
          const RotorVector raw = alloc.inverse_sq(w);
          const bool feasible = (raw.array() >= lo).all() && (raw.array() <= hi).all();
          const AllocationResult r = alloc.allocate(w);
          ASSERT_EQ(r.saturated, !feasible) << "wrench " << w.transpose();
          ASSERT_TRUE((r.rotor_speed_radps.array() >= airframe.rotor_speed_min_radps).all());
          ASSERT_TRUE((r.rotor_speed_radps.array() <= airframe.rotor_speed_max_radps).all());
          const BodyWrench back = mixer * r.rotor_speed_radps.cwiseAbs2();
          if (feasible) {
            ++unsaturated;
            ASSERT_LT(wrench_error(back, w, scale), 1e-12) << "wrench " << w.transpose();
          } else {
            ++saturated;
          }
        }
      }
    }
  }
  // The grid must exercise both branches.
  EXPECT_GT(unsaturated, 1000);
  EXPECT_GT(saturated, 1000);
}

INSTANTIATE_TEST_SUITE_P(Airframes, AllocationGrid, ::testing::Values("x500", "crazyflie2"));

// Given a hover thrust with a roll torque too big to fit with yaw, when allocated, then roll and
// collective are kept exactly and only yaw is reduced.
TEST(MotorAllocation, YawGivesWayFirst) {
  const physics::Airframe airframe = physics::load_airframe_by_name("x500");
  const MotorAllocation alloc = allocation_for(airframe);
  const BodyWrench scale = wrench_scale(alloc);
  const double hover = airframe.mass_kg * physics::kGravityMps2;
  const BodyWrench w(hover, 0.2 * scale(1), 0.0, 0.4 * scale(3));
  const AllocationResult r = alloc.allocate(w);
  ASSERT_TRUE(r.saturated);
  EXPECT_DOUBLE_EQ(r.roll_pitch_scale, 1.0);
  EXPECT_NEAR(r.collective_change_N, 0.0, 1e-12);
  EXPECT_LT(r.yaw_scale, 1.0);
  EXPECT_GT(r.yaw_scale, 0.0);
  EXPECT_NEAR(r.wrench_achieved(0), w(0), 1e-9 * scale(0));
  EXPECT_NEAR(r.wrench_achieved(1), w(1), 1e-9 * scale(1));
  EXPECT_NEAR(r.wrench_achieved(3), r.yaw_scale * w(3), 1e-9 * scale(3));
}

// Given a pitch torque that fits only at a higher collective than requested (near idle), when
// allocated, then pitch is kept and the collective rises (roll/pitch before collective).
TEST(MotorAllocation, RollPitchKeptBeforeCollectiveNearIdle) {
  const physics::Airframe airframe = physics::load_airframe_by_name("x500");
  const MotorAllocation alloc = allocation_for(airframe);
  const BodyWrench scale = wrench_scale(alloc);
  const BodyWrench w(0.02 * scale(0), 0.0, 0.2 * scale(2), 0.0);
  const AllocationResult r = alloc.allocate(w);
  ASSERT_TRUE(r.saturated);
  EXPECT_DOUBLE_EQ(r.roll_pitch_scale, 1.0);
  EXPECT_GT(r.collective_change_N, 0.0);
  EXPECT_NEAR(r.wrench_achieved(2), w(2), 1e-9 * scale(2));
}

// Given a roll/pitch torque larger than the rotors can make at any collective, when allocated,
// then the torque keeps its direction at a reduced magnitude and the rotors hit both limits.
TEST(MotorAllocation, OversizedTorqueIsScaledKeepingDirection) {
  const physics::Airframe airframe = physics::load_airframe_by_name("crazyflie2");
  const MotorAllocation alloc = allocation_for(airframe);
  const BodyWrench scale = wrench_scale(alloc);
  const BodyWrench w(0.5 * scale(0), 3.0 * scale(1), -2.0 * scale(2), 0.0);
  const AllocationResult r = alloc.allocate(w);
  ASSERT_TRUE(r.saturated);
  EXPECT_GT(r.roll_pitch_scale, 0.0);
  EXPECT_LT(r.roll_pitch_scale, 1.0);
  EXPECT_NEAR(r.wrench_achieved(1) / r.wrench_achieved(2), w(1) / w(2), 1e-9);
  const double hi = airframe.rotor_speed_max_radps * airframe.rotor_speed_max_radps;
  EXPECT_NEAR(r.rotor_speed_sq.maxCoeff(), hi, 1e-9 * hi);
  EXPECT_NEAR(r.rotor_speed_sq.minCoeff(), airframe.rotor_speed_min_radps * airframe.rotor_speed_min_radps, 1e-9 * hi);
}

// Given a hexarotor (N ≠ 4), when a feasible wrench is allocated, then the pseudo-inverse gives
// it back exactly and spreads the thrust evenly at zero torque.
TEST(MotorAllocation, HexarotorPseudoInverse) {
  physics::Airframe hex = physics::load_airframe_by_name("x500");
  hex.rotors.clear();
  for (int i = 0; i < 6; ++i) {
    const double angle = i * M_PI / 3.0;
    hex.rotors.push_back({Eigen::Vector3d(0.25 * std::cos(angle), 0.25 * std::sin(angle), 0.0), i % 2 ? -1 : 1});
  }
  const MotorAllocation alloc = allocation_for(hex);
  const BodyWrench hover(hex.mass_kg * physics::kGravityMps2, 0.0, 0.0, 0.0);
  const AllocationResult r = alloc.allocate(hover);
  ASSERT_FALSE(r.saturated);
  EXPECT_LT((r.rotor_speed_radps.array() - r.rotor_speed_radps(0)).abs().maxCoeff(), 1e-9);
  const BodyWrench w(20.0, 0.3, -0.2, 0.05);
  const AllocationResult r2 = alloc.allocate(w);
  ASSERT_FALSE(r2.saturated);
  EXPECT_LT(wrench_error(r2.wrench_achieved, w, wrench_scale(alloc)), 1e-12);
}

// Given a non-finite wrench, when allocated, then rotors idle and nothing is NaN.
TEST(MotorAllocation, NonFiniteWrenchIdles) {
  const physics::Airframe airframe = physics::load_airframe_by_name("x500");
  const MotorAllocation alloc = allocation_for(airframe);
  const AllocationResult r = alloc.allocate(BodyWrench(NAN, 0.0, 0.0, 0.0));
  EXPECT_TRUE(r.saturated);
  EXPECT_TRUE(r.rotor_speed_radps.allFinite());
  EXPECT_TRUE((r.rotor_speed_radps.array() == airframe.rotor_speed_min_radps).all());
}

// Given bad construction input, then the message names the bad value.
TEST(MotorAllocation, RejectsBadInput) {
  const physics::Airframe airframe = physics::load_airframe_by_name("x500");
  const MixerMatrix m = physics::mixer_matrix(airframe);
  EXPECT_THROW((void)MotorAllocation(m, 100.0, 50.0), std::invalid_argument);
  MixerMatrix rank3 = m;
  rank3.row(3) = rank3.row(0) * 1e-2;
  try {
    (void)MotorAllocation(rank3, 0.0, 1000.0);
    FAIL() << "rank-deficient mixer accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("rank 3"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace perch::control
