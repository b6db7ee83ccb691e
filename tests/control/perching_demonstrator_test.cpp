// The perching demonstrator: the planned reference meets its boundary conditions, the braking
// acceleration puts the thrust along the plate normal and the approach on the plate's free side,
// and the action is the controller's tracking law in the §6.1.3 action.
#include "control/perching_demonstrator.h"

#include <cmath>

#include <gtest/gtest.h>

#include "physics/rotor_model.h"

namespace perch::control {
namespace {

GeometricControllerParams gains() {
  GeometricControllerParams g;
  g.k_p_Npm = Eigen::Vector3d(18.0, 18.0, 50.0);
  g.k_v_Nspm = Eigen::Vector3d(10.8, 10.8, 20.0);
  return g;
}

Eigen::Vector3d normal(double theta) { return Eigen::Vector3d(0.0, std::sin(theta), std::cos(theta)); }

// Given a plan from rest to a goal on a π/4 plate, then r(0) = p0 and ṙ(0) = r̈(0) = 0, r(T) = p_g,
// ṙ(T) = 0 and r̈(T) = a_b; past T the reference backs off along the braking arc.
TEST(PerchingDemonstrator, ReferenceMeetsBoundaryConditions) {
  PerchingDemonstratorParams params;
  PerchingDemonstrator demo(params, gains(), 2.0, PolicyActionParams{2.0, 0.0, 0.0});
  const Eigen::Vector3d p0(0.1, 0.2, 1.9), pg(0.0, -1.8, 1.95);
  demo.reset(p0, pg, normal(M_PI / 4));
  const ReferencePoint start = demo.reference(0.0);
  EXPECT_NEAR((start.p - Eigen::Vector2d(0.2, 1.9)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(start.v.norm(), 0.0, 1e-12);
  EXPECT_NEAR(start.a.norm(), 0.0, 1e-12);
  const double T = params.duration_s;
  const ReferencePoint end = demo.reference(T - 1e-9);
  EXPECT_NEAR((end.p - Eigen::Vector2d(-1.8, 1.95)).norm(), 0.0, 1e-6);
  EXPECT_NEAR(end.v.norm(), 0.0, 1e-6);
  EXPECT_NEAR((end.a - demo.braking_acceleration()).norm(), 0.0, 1e-6);
  const ReferencePoint after = demo.reference(T + 0.2);
  EXPECT_NEAR((after.p - Eigen::Vector2d(-1.8, 1.95) - 0.5 * demo.braking_acceleration() * 0.04).norm(), 0.0, 1e-12);
}

// Given any incline, then a_b + g e_z is parallel to the normal with magnitude c g, and
// a_b points away from the plate (a_b · n > 0).
TEST(PerchingDemonstrator, BrakingThrustAlongNormal) {
  PerchingDemonstratorParams params;
  PerchingDemonstrator demo(params, gains(), 2.0, PolicyActionParams{2.0, 0.0, 0.0});
  for (double theta : {0.0, M_PI / 8, M_PI / 4, M_PI / 3}) {
    demo.reset(Eigen::Vector3d(0, 0, 1.8), Eigen::Vector3d(0, -1.8, 1.9), normal(theta));
    const Eigen::Vector2d n(std::sin(theta), std::cos(theta));
    const Eigen::Vector2d thrust = demo.braking_acceleration() + Eigen::Vector2d(0.0, physics::kGravityMps2);
    EXPECT_NEAR(thrust.x() * n.y() - thrust.y() * n.x(), 0.0, 1e-12) << theta;  // parallel
    EXPECT_NEAR(thrust.norm(), params.braking_thrust_ratio * physics::kGravityMps2, 1e-12);
    EXPECT_GT(demo.braking_acceleration().dot(n), 0.0) << theta;
  }
}

// Given the state on the reference (moving with it), then the action is the feed-forward part
// alone, −(K_v ṙ + m r̈(t + lead)) / (K_p s); off the reference it adds G_p (p − r)/s, a velocity
// off the reference (G_v − 1) K_v Δv / (K_p s); it saturates at ±1.
TEST(PerchingDemonstrator, ActionIsTheTrackingLaw) {
  PerchingDemonstratorParams params;
  params.lead_s = 0.05;
  params.position_gain = 2.0;
  params.velocity_gain = 1.5;
  const double s = 2.0, m = 2.0;
  PerchingDemonstrator demo(params, gains(), m, PolicyActionParams{s, 0.0, 0.0});
  demo.reset(Eigen::Vector3d(0, 0, 1.8), Eigen::Vector3d(0, -1.8, 1.9), normal(M_PI / 8));
  const double t = 1.0;
  const ReferencePoint r = demo.reference(t);
  const Eigen::Vector2d a_ff = demo.reference(t + params.lead_s).a;
  physics::RigidBodyState on;
  on.p_WB_W = Eigen::Vector3d(0.0, r.p.x(), r.p.y());
  on.v_WB_W = Eigen::Vector3d(0.0, r.v.x(), r.v.y());
  const Eigen::Vector2d expected(-(10.8 * r.v.x() + m * a_ff.x()) / (18.0 * s),
                                 -(20.0 * r.v.y() + m * a_ff.y()) / (50.0 * s));
  EXPECT_NEAR((demo.act(on, t) - expected).norm(), 0.0, 1e-12);
  physics::RigidBodyState off = on;
  off.p_WB_W.z() += 0.1;
  EXPECT_NEAR(demo.act(off, t).y() - expected.y(), 2.0 * 0.1 / s, 1e-12);
  physics::RigidBodyState fast = on;
  fast.v_WB_W.y() += 0.4;
  EXPECT_NEAR(demo.act(fast, t).x() - expected.x(), 0.5 * 10.8 * 0.4 / (18.0 * s), 1e-12);
  physics::RigidBodyState far = on;
  far.p_WB_W.y() += 50.0;
  EXPECT_EQ(demo.act(far, t).x(), 1.0);
}

TEST(PerchingDemonstrator, RejectsBadParams) {
  PerchingDemonstratorParams params;
  params.braking_thrust_ratio = 1.0;
  EXPECT_THROW(params.validate(), std::invalid_argument);
  params = PerchingDemonstratorParams{};
  params.duration_s = 0.0;
  EXPECT_THROW(params.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace perch::control
