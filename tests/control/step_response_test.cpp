// Closed-loop step responses in the physics twin (the numbers of docs/control.md).
// Stated settling times (band 5 cm): y ≤ 2.0 s, z ≤ 1.5 s for both airframes at nominal
// dynamics; ≤ 3.0 s with mass and inertia ±10 % (where the z band is 5 cm around the setpoint,
// which the controller's mass mismatch sag of ≤ 4 cm must stay inside).
#include "control/step_response.h"

#include <cmath>

#include <gtest/gtest.h>

#include "physics/airframe.h"

namespace perch::control {
namespace {

class StepResponse : public ::testing::TestWithParam<const char*> {
 protected:
  physics::Airframe airframe_ = physics::load_airframe_by_name(GetParam());
  GeometricControllerParams gains_ = load_controller_params_by_name(GetParam());
};

// Given a 1 m step in y, then it settles into ±5 cm within 2 s, overshoots < 10 %, holds x and
// z within 3 cm and yaw within 0.01 rad (yaw hold while manoeuvring).
TEST_P(StepResponse, OneMetreInY) {
  StepResponseSpec spec;
  spec.axis = StepAxis::kY;
  const StepResponseMetrics m = measure_step_response(airframe_, gains_, spec);
  ASSERT_TRUE(m.finite);
  ASSERT_TRUE(m.settled());
  EXPECT_LE(m.settling_time_s, 2.0);
  EXPECT_LT(m.overshoot_pct, 10.0);
  EXPECT_LT(m.max_cross_error_m, 0.03);
  EXPECT_LT(m.max_abs_yaw_rad, 0.01);
  EXPECT_LT(m.final_error, 0.005);
}

// Given a 1 m step in z (up) and one of −1 m (down), then each settles into ±5 cm within 1.5 s.
TEST_P(StepResponse, OneMetreInZ) {
  for (const double step : {1.0, -1.0}) {
    StepResponseSpec spec;
    spec.axis = StepAxis::kZ;
    spec.step = step;
    const StepResponseMetrics m = measure_step_response(airframe_, gains_, spec);
    ASSERT_TRUE(m.finite);
    ASSERT_TRUE(m.settled()) << "step " << step;
    EXPECT_LE(m.settling_time_s, 1.5) << "step " << step;
    EXPECT_LT(m.overshoot_pct, 10.0) << "step " << step;
    EXPECT_LT(m.max_cross_error_m, 0.01) << "step " << step;
  }
}

// Given a 0.5 rad heading step, then yaw settles within 0.05 rad in 1.5 s without moving the
// drone more than 1 cm.
TEST_P(StepResponse, YawStep) {
  StepResponseSpec spec;
  spec.axis = StepAxis::kYaw;
  spec.step = 0.5;
  const StepResponseMetrics m = measure_step_response(airframe_, gains_, spec);
  ASSERT_TRUE(m.settled());
  EXPECT_LE(m.settling_time_s, 1.5);
  EXPECT_LT(m.max_cross_error_m, 0.01);
  EXPECT_LT(m.final_error, 0.005);
}

// Given a start rolled by 60° at rest, when holding the start position, then the drone rights
// itself (height back within 5 cm by 1.5 s), drifts < 0.5 m sideways, and is back within 5 cm of
// its start by 3 s with its heading held.
TEST_P(StepResponse, RecoversFromSixtyDegreeTilt) {
  StepResponseSpec spec;
  spec.axis = StepAxis::kZ;
  spec.step = 0.0;
  spec.start_W = Eigen::Vector3d(0.0, 0.0, 3.0);
  spec.initial_roll_rad = M_PI / 3.0;
  spec.duration_s = 3.0;
  const StepResponseMetrics m = measure_step_response(airframe_, gains_, spec);
  ASSERT_TRUE(m.finite);
  ASSERT_TRUE(m.settled());
  EXPECT_LE(m.settling_time_s, 1.5);
  EXPECT_LT(m.max_cross_error_m, 0.5);
  EXPECT_LT(m.final_error, 0.05);
  EXPECT_LT(m.max_abs_yaw_rad, 0.05);
  EXPECT_LT(m.final_position_error_m, 0.05);
}

// Given mass and inertia at ±10 % (all four corners; the controller keeps the nominal model),
// then 1 m steps in y and z still settle into ±5 cm within 3 s.
TEST_P(StepResponse, SettlesWithMassAndInertiaOffByTenPercent) {
  for (const double mass : {0.9, 1.1}) {
    for (const double inertia : {0.9, 1.1}) {
      for (const StepAxis axis : {StepAxis::kY, StepAxis::kZ}) {
        StepResponseSpec spec;
        spec.axis = axis;
        spec.duration_s = 4.0;
        spec.mu.mass_scale = mass;
        spec.mu.inertia_scale = Eigen::Vector3d::Constant(inertia);
        const StepResponseMetrics m = measure_step_response(airframe_, gains_, spec);
        const std::string what = std::string("mass ×") + std::to_string(mass) + " inertia ×" + std::to_string(inertia) +
                                 " axis " + to_string(axis);
        ASSERT_TRUE(m.finite) << what;
        ASSERT_TRUE(m.settled()) << what;
        EXPECT_LE(m.settling_time_s, 3.0) << what;
        EXPECT_LT(m.final_speed_mps, 0.01) << what;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Airframes, StepResponse, ::testing::Values("x500", "crazyflie2"));

TEST(StepResponseSpec, RejectsBadValues) {
  StepResponseSpec spec;
  spec.duration_s = -1.0;
  EXPECT_THROW(spec.validate(), std::invalid_argument);
  EXPECT_THROW((void)parse_step_axis("roll"), std::invalid_argument);
}

}  // namespace
}  // namespace perch::control
