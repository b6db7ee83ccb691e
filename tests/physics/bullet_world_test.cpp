// Tests of physics/bullet_world: contact bookkeeping (which child touches what) and resting
// contacts that stay put (no single-step manifold drop-outs, see kStaticAabbPad_m).
#include "physics/bullet_world.h"

#include <cmath>

#include <gtest/gtest.h>

#include "physics/drop_scenario.h"
#include "physics/twin.h"

namespace perch::physics {
namespace {

// The light Crazyflie resting on a flat plate with motors off: every step, all four feet in
// contact and nothing spinning it up (before the AABB pad, manifolds dropped out every ~0.3 s
// and kicked it to 0.3 rad/s).
TEST(BulletWorld, RestingFeetStayInContactEveryStep) {
  for (const char* name : {"crazyflie2", "x500"}) {
    Twin twin(load_airframe_by_name(name), SceneParams{});
    DropSpec spec;
    spec.height_m = 0.002;
    spec.speed_mps = 0.05;
    const DropResult r = run_drop(twin, spec);
    ASSERT_EQ(r.report.outcome, Outcome::kLanded) << name << ": " << r.report.detail;
    const Eigen::VectorXd off = Eigen::VectorXd::Zero(4);
    for (int k = 0; k < 1000; ++k) {
      (void)twin.step(off);
      ASSERT_EQ(twin.contacts().feet_on_plate_mask, 0xfu) << name << " step " << k;
      ASSERT_FALSE(twin.contacts().frame_on_plate) << name;
      ASSERT_LT(twin.state().w_WB_B.norm(), 0.01) << name << " step " << k;
    }
  }
}

// Upside down on the ground: only the frame touches, and it is reported as the frame.
TEST(BulletWorld, FrameContactIsReportedAsFrame) {
  const Airframe a = load_airframe_by_name("x500");
  BulletWorld world(a, SceneParams{});
  world.set_mass_properties(a.mass_kg, a.inertia_diag_kgm2);
  RigidBodyState s;
  s.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
  s.p_WB_W = Eigen::Vector3d(5.0, 5.0, a.body_half_extents_m.z() + 0.001);
  world.set_drone_state(s);
  ContactSummary c;
  for (int k = 0; k < 20; ++k) {
    world.step(0.002);
    c = world.contacts(0.002);
  }
  EXPECT_TRUE(c.frame_on_other);
  EXPECT_TRUE(c.touches_ground);
  EXPECT_EQ(c.feet_on_other_mask, 0u);
  EXPECT_EQ(c.feet_on_plate_mask, 0u);
}

// Two feet on one side touch the ground first when the drone is rolled: bits 0 and 1 (the +y
// feet of the x500 file) and nothing else.
TEST(BulletWorld, FootBitsFollowTheAirframeFileOrder) {
  const Airframe a = load_airframe_by_name("x500");
  BulletWorld world(a, SceneParams{});
  RigidBodyState s;
  s.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitX()));  // +y side down
  const Eigen::Vector3d foot_W = s.q_WB * a.feet[0].p_BF_B;
  s.p_WB_W = Eigen::Vector3d(5.0, 5.0, -foot_W.z() + a.feet[0].radius_m + 0.0005);
  world.set_drone_state(s);
  world.step(0.002);
  const ContactSummary c = world.contacts(0.002);
  EXPECT_EQ(c.feet_on_other_mask, 0x3u);
  EXPECT_FALSE(c.frame_on_other);
}

}  // namespace
}  // namespace perch::physics
