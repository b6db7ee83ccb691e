// Tests of physics/landing_judge: the judge's logic on synthetic contacts, and the contact cases
// of the issue in the Bullet twin (real contact, not a threshold on a number).
#include "physics/landing_judge.h"

#include <cmath>

#include <gtest/gtest.h>

#include "physics/drop_scenario.h"
#include "physics/rotor_model.h"
#include "physics/twin.h"

namespace perch::physics {
namespace {

// ---- The judge alone, with hand-made contacts. ----
class JudgeLogic : public ::testing::Test {
 protected:
  void SetUp() override {
    plate_ = plate_frame(SceneParams{});
    judge_.reset(LandingJudgeParams{}, plate_, Eigen::Vector2d(0.35, 0.35), Eigen::Vector3d::Zero(), 4, 10.0);
    before_.p_WB_W = plate_.p_WP_W + Eigen::Vector3d(0, 0, 0.23);
    before_.v_WB_W = Eigen::Vector3d(0, 0, -0.5);
    after_ = before_;
  }
  Outcome feed(double t, const ContactSummary& c, bool idle = true) {
    JudgeStepInput in;
    in.time_s = t;
    in.state_before = &before_;
    in.state_after = &after_;
    in.rotors_at_idle = idle;
    in.contacts = c;
    return judge_.update(in);
  }
  PlateFrame plate_{};
  LandingJudge judge_;
  RigidBodyState before_, after_;
};

TEST_F(JudgeLogic, FrameFirstContactIsACrash) {
  ContactSummary c;
  c.frame_on_plate = true;
  c.feet_on_plate_mask = 0x3;
  EXPECT_EQ(feed(0.1, c), Outcome::kCrashed);
  EXPECT_DOUBLE_EQ(judge_.report().touchdown_speed_mps, 0.5);
}

TEST_F(JudgeLogic, FeetOnTheGroundBeforeThePlateIsACrash) {
  ContactSummary c;
  c.feet_on_other_mask = 0xf;
  c.touches_ground = true;
  EXPECT_EQ(feed(0.1, c), Outcome::kCrashed);
}

TEST_F(JudgeLogic, TooTiltedTouchdownIsACrash) {
  before_.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()));
  ContactSummary c;
  c.feet_on_plate_mask = 0x1;
  EXPECT_EQ(feed(0.1, c), Outcome::kCrashed);
  EXPECT_NEAR(judge_.report().tilt_error_rad, 0.3, 1e-12);
}

TEST_F(JudgeLogic, RestMustHoldForTheWholeWindowWithMotorsIdle) {
  ContactSummary feet;
  feet.feet_on_plate_mask = 0xf;
  ASSERT_EQ(feed(1.0, feet), Outcome::kInFlight);
  EXPECT_TRUE(judge_.report().touched_down);
  after_.v_WB_W.setZero();
  ASSERT_EQ(feed(1.1, feet, /*idle=*/false), Outcome::kInFlight);  // motors not idle: not at rest
  ASSERT_EQ(feed(1.2, feet), Outcome::kInFlight);                  // rest window starts
  ASSERT_EQ(feed(1.5, feet), Outcome::kInFlight);
  EXPECT_EQ(feed(1.7, feet), Outcome::kLanded);
  EXPECT_NEAR(judge_.report().time_to_rest_s, 0.2, 1e-12);
}

TEST_F(JudgeLogic, TimeoutAndOutOfBounds) {
  EXPECT_EQ(feed(5.0, {}), Outcome::kInFlight);
  EXPECT_EQ(feed(10.0, {}), Outcome::kTimeout);
  judge_.reset(LandingJudgeParams{}, plate_, Eigen::Vector2d(0.35, 0.35), Eigen::Vector3d::Zero(), 4, 10.0);
  after_.p_WB_W = Eigen::Vector3d(0, 20.5, 1.0);
  EXPECT_EQ(feed(0.1, {}), Outcome::kOutOfBounds);
}

// ---- The contact cases in the Bullet twin. ----
Twin make_twin(const char* airframe, double angle_rad, double friction = SceneParams{}.plate_friction) {
  SceneParams scene;
  scene.plate_angle_rad = angle_rad;
  scene.plate_friction = friction;
  return Twin(load_airframe_by_name(airframe), scene);
}

TEST(TwinContact, SlowFeetFirstDropOnPiOver8Lands) {
  Twin twin = make_twin("x500", M_PI / 8);
  const DropResult r = run_drop(twin, DropSpec{});
  EXPECT_EQ(r.report.outcome, Outcome::kLanded) << r.report.detail;
  EXPECT_LT(r.report.touchdown_speed_mps, 1.0);
  EXPECT_LT(r.report.tilt_error_rad, 0.05);
  EXPECT_GE(r.report.time_to_rest_s, 0.0);
  // It rests on the plate, near where it touched down.
  const PlateFrame p = twin.plate();
  const Eigen::Vector3d p_PB_P = p.R_WP.transpose() * (twin.state().p_WB_W - p.p_WP_W);
  EXPECT_LT(p_PB_P.head<2>().norm(), 0.1);
  EXPECT_NEAR(p_PB_P.z(), com_height_on_feet_m(twin.airframe()), 0.01);
}

TEST(TwinContact, ThreeMetresPerSecondImpactCrashes) {
  Twin twin = make_twin("x500", M_PI / 8);
  DropSpec spec;
  spec.height_m = 0.02;
  spec.speed_mps = 3.0;
  const DropResult r = run_drop(twin, spec);
  EXPECT_EQ(r.report.outcome, Outcome::kCrashed);
  EXPECT_NEAR(r.report.touchdown_speed_mps, 3.0, 0.05);
}

// Plates steeper than the friction cone: the Crazyflie (wide, low: it slides before it tips) on
// π/3 with the rubber pad (tan π/3 = 1.73 > 1.2), and the x500 on π/8 with a slippery plate
// (tan π/8 = 0.41 > 0.3, below its ≈ 30° tip-over angle).
TEST(TwinContact, PlateSteeperThanFrictionSlidesOff) {
  {
    Twin twin = make_twin("crazyflie2", M_PI / 3);
    DropSpec spec;
    spec.height_m = 0.005;
    const DropResult r = run_drop(twin, spec);
    EXPECT_EQ(r.report.outcome, Outcome::kSlidOff) << r.report.detail;
    EXPECT_TRUE(r.report.touched_down);
  }
  {
    Twin twin = make_twin("x500", M_PI / 8, 0.3);
    DropSpec spec;
    spec.height_m = 0.005;
    const DropResult r = run_drop(twin, spec);
    EXPECT_EQ(r.report.outcome, Outcome::kSlidOff) << r.report.detail;
  }
}

// The same slow drop on π/4 holds the Crazyflie (tan π/4 = 1 < 1.2) and tips the x500 (its skids
// span ±0.13 m under a CoM 0.227 m up: static tip-over at atan(0.13/0.227) ≈ 0.52 rad).
TEST(TwinContact, PiOver4HoldsTheCrazyflieAndTipsTheX500) {
  DropSpec spec;
  spec.height_m = 0.02;
  Twin cf = make_twin("crazyflie2", M_PI / 4);
  EXPECT_EQ(run_drop(cf, spec).report.outcome, Outcome::kLanded);
  Twin x500 = make_twin("x500", M_PI / 4);
  EXPECT_EQ(run_drop(x500, spec).report.outcome, Outcome::kTippedOver);
}

TEST(TwinContact, FlyingIntoThePoleCrashes) {
  Twin twin = make_twin("x500", M_PI / 8);
  RigidBodyState s0;
  s0.p_WB_W = Eigen::Vector3d(0.0, -1.0, 1.0);  // below the housing (1.5 m), in front of the pole
  s0.v_WB_W = Eigen::Vector3d(0.0, -2.0, 0.0);
  twin.reset(s0);
  const Eigen::VectorXd hover = Eigen::VectorXd::Constant(4, hover_rotor_speed_radps(twin.airframe()));
  StepStatus status = StepStatus::kRunning;
  for (int k = 0; k < 1000 && status == StepStatus::kRunning; ++k) status = twin.step(hover);
  EXPECT_EQ(twin.judge().outcome, Outcome::kCrashed) << twin.judge().detail;
  EXPECT_TRUE(twin.contacts().touches_pole);
  EXPECT_TRUE(twin.camera_contact());
  EXPECT_NEAR(twin.judge().touchdown_time_s, (1.0 - 0.05 - 0.177) / 2.0, 0.01);
}

}  // namespace
}  // namespace perch::physics
