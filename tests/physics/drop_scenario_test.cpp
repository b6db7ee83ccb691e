// Tests of physics/drop_scenario: the plan's geometry, its closed-form timing against the twin,
// and the refusal of swings that would start under the ground.
#include "physics/drop_scenario.h"

#include <cmath>

#include <gtest/gtest.h>

namespace perch::physics {
namespace {

SceneParams at_angle(double angle) {
  SceneParams s;
  s.plate_angle_rad = angle;
  return s;
}

TEST(PlanDrop, StartsAlignedWithTheFeetAtTheRequestedHeight) {
  const Airframe a = load_airframe_by_name("x500");
  const SceneParams scene = at_angle(M_PI / 8);
  DropSpec spec;
  spec.height_m = 0.3;
  const DropPlan plan = plan_drop(a, scene, spec);
  const PlateFrame plate = plate_frame(scene);
  EXPECT_LT((plan.s0.z_B_W() - plate.normal_W()).norm(), 1e-12);
  const Eigen::Vector3d p_PB_P = plate.R_WP.transpose() * (plan.s0.p_WB_W - plate.p_WP_W);
  EXPECT_NEAR(p_PB_P.z(), 0.3 + com_height_on_feet_m(a), 1e-12);
  EXPECT_GT(p_PB_P.y(), 0.0);  // starts downhill of the centre, swinging uphill
  const Eigen::Vector3d v_P = plate.R_WP.transpose() * plan.s0.v_WB_W;
  EXPECT_NEAR(v_P.z(), -spec.speed_mps, 1e-12);
  EXPECT_LT(v_P.y(), 0.0);
}

// The twin touches down within a few steps of the closed-form time, near the plate centre and
// with almost no velocity along the plate.
TEST(RunDrop, TouchdownMatchesThePlan) {
  Twin twin(load_airframe_by_name("x500"), at_angle(M_PI / 8));
  const DropResult r = run_drop(twin, DropSpec{});
  EXPECT_NEAR(r.report.touchdown_time_s, r.plan.planned_touchdown_time_s, 0.02);
  EXPECT_NEAR(r.report.touchdown_normal_speed_mps, r.plan.planned_touchdown_speed_mps, 0.03);
  EXPECT_LT(r.report.touchdown_p_PB_P.head<2>().norm(), 0.03);
}

// μ's friction reaches the contact: at 0.8 rad the pad's 1.2 holds x500_perch (tan 0.8 = 1.03),
// and half of it (0.6) lets it slide off.
TEST(RunDrop, FrictionScaleOfMuReachesThePlateContact) {
  Twin twin(load_airframe_by_name("x500_perch"), at_angle(0.8));
  DynamicsParams slippery;
  slippery.friction_scale = 0.5;
  EXPECT_EQ(run_drop(twin, DropSpec{}).report.outcome, Outcome::kLanded);
  EXPECT_EQ(run_drop(twin, DropSpec{}, slippery).report.outcome, Outcome::kSlidOff);
  EXPECT_EQ(run_drop(twin, DropSpec{}).report.outcome, Outcome::kLanded);  // a reset restores it
}

TEST(PlanDrop, RefusesASwingThatStartsUnderTheGround) {
  try {
    (void)plan_drop(load_airframe_by_name("x500"), at_angle(M_PI / 3), DropSpec{});
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("height"), std::string::npos) << e.what();
  }
}

TEST(PlanDrop, RejectsAThrustFractionOfOne) {
  DropSpec spec;
  spec.thrust_fraction = 1.0;
  EXPECT_THROW((void)plan_drop(load_airframe_by_name("x500"), SceneParams{}, spec), std::invalid_argument);
}

}  // namespace
}  // namespace perch::physics
