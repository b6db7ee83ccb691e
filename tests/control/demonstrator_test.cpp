// Demonstrators: the saturated proportional law, seeded waypoints, and closed-loop success in the
// twin over 100 seeded episodes with randomized dynamics.
#include "control/demonstrator.h"

#include <cmath>

#include <gtest/gtest.h>

#include "physics/airframe.h"
#include "physics/dynamics_params.h"
#include "physics/scene.h"

namespace perch::control {
namespace {

// The goal-position region: per-axis tolerance of training::GoalTolerance::position_m (0.1 m),
// restated here because control does not depend on training.
constexpr double kGoalRegionM = 0.1;
// The goal CoM is this far (along the plate normal) above the point where the lowest foot would
// touch: "just above" the plate, clear of the ±4 cm height sag a ±10 % mass error leaves.
constexpr double kGoalClearanceM = 0.1;

physics::RigidBodyState at(const Eigen::Vector3d& p) {
  physics::RigidBodyState s;
  s.p_WB_W = p;
  return s;
}

// Given a target far away and one close by, then the action saturates at ±1 far away and is
// (p − target)/s close by (saturated proportional, in the §6.1.3 sign convention e_p = p − p_des).
TEST(Demonstrator, SaturatedProportionalLaw) {
  DemonstratorParams params;
  params.kind = DemonstratorParams::Kind::kDirect;
  Demonstrator demo(params, PolicyActionParams{0.5, 0.0, 0.0});
  std::mt19937_64 rng(1);
  const Eigen::Vector3d goal(0.0, -2.0, 2.0);
  demo.reset(goal, rng);
  EXPECT_EQ(demo.act(at(Eigen::Vector3d(0.0, 0.0, 2.0))), Eigen::Vector2d(1.0, 0.0));
  EXPECT_EQ(demo.act(at(Eigen::Vector3d(0.0, -4.0, 0.0))), Eigen::Vector2d(-1.0, -1.0));
  const Eigen::Vector2d a = demo.act(at(Eigen::Vector3d(0.3, -1.9, 1.85)));
  EXPECT_NEAR(a(0), 0.1 / 0.5, 1e-12);
  EXPECT_NEAR(a(1), -0.15 / 0.5, 1e-12);
}

// Given the same seed, then the same waypoint; a different seed, a different one; the waypoint
// lies in the documented box; the demonstrator moves on once it is reached.
TEST(Demonstrator, SeededWaypoint) {
  const DemonstratorParams params;  // kViaWaypoint
  Demonstrator a(params);
  Demonstrator b(params);
  const Eigen::Vector3d goal(0.0, -2.0, 2.0);
  std::mt19937_64 rng_a(42);
  std::mt19937_64 rng_b(42);
  a.reset(goal, rng_a);
  b.reset(goal, rng_b);
  EXPECT_EQ(a.waypoint(), b.waypoint());
  const Eigen::Vector3d d = a.waypoint() - goal;
  EXPECT_EQ(d.x(), 0.0);
  EXPECT_GE(d.y(), params.waypoint_dy_lo_m);
  EXPECT_LE(d.y(), params.waypoint_dy_hi_m);
  EXPECT_GE(d.z(), params.waypoint_dz_lo_m);
  EXPECT_LE(d.z(), params.waypoint_dz_hi_m);
  std::mt19937_64 rng_c(43);
  b.reset(goal, rng_c);
  EXPECT_NE(a.waypoint(), b.waypoint());

  EXPECT_FALSE(a.on_final_leg());
  (void)a.act(at(a.waypoint() + Eigen::Vector3d(0.0, 0.05, 0.0)));
  EXPECT_TRUE(a.on_final_leg());
  EXPECT_EQ(a.target(), goal);
}

// Given 100 seeded episodes per airframe and demonstrator kind — incline angles of the benchmark
// (design.md §8) in turn, start near the origin at the goal's height ± 0.3 m, dynamics drawn from
// the default randomization ranges — when flown for 5 s, then in ≥ 95 of them the drone enters
// the goal-position region and never touches the camera.
class DemonstratorEpisodes : public ::testing::TestWithParam<std::tuple<const char*, DemonstratorParams::Kind>> {};

TEST_P(DemonstratorEpisodes, ReachGoalRegionWithoutTouchingTheCamera) {
  const auto [airframe_name, kind] = GetParam();
  const physics::Airframe airframe = physics::load_airframe_by_name(airframe_name);
  ClosedLoopOptions options;
  options.max_policy_steps = 250;  // 5 s at 50 Hz
  options.stop_on_camera_contact = true;
  ClosedLoop loop(airframe, physics::SceneParams{}, load_controller_params_by_name(airframe_name), options);
  DemonstratorParams params;
  params.kind = kind;
  Demonstrator demo(params, options.action);
  const physics::RandomizationRanges ranges;
  constexpr double kAngles[] = {0.0, M_PI / 16, M_PI / 8, 3 * M_PI / 16, M_PI / 4, 5 * M_PI / 16, M_PI / 3};

  int successes = 0;
  int contacts = 0;
  std::vector<PolicyStepRecord> records;
  for (int episode = 0; episode < 100; ++episode) {
    std::mt19937_64 rng(1000 + static_cast<uint64_t>(episode));
    loop.twin().set_plate_angle(kAngles[episode % 7]);
    const Eigen::Vector3d goal = physics::landing_point_W(airframe, loop.twin().plate(), kGoalClearanceM);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    physics::RigidBodyState s0;
    s0.p_WB_W = Eigen::Vector3d(0.2 * u(rng), 0.3 * u(rng), goal.z() + 0.3 * u(rng));
    loop.reset(s0, physics::draw_dynamics(ranges, rng));
    demo.reset(goal, rng);
    const RolloutEnd end = loop.run(demo.as_policy(), records);
    bool reached = false;
    for (const PolicyStepRecord& r : records) {
      reached = reached || (r.next_state.p_WB_W - goal).cwiseAbs().maxCoeff() < kGoalRegionM;
    }
    const bool touched = end == RolloutEnd::kCameraContact;
    contacts += touched ? 1 : 0;
    successes += (reached && !touched && end == RolloutEnd::kMaxSteps) ? 1 : 0;
  }
  EXPECT_GE(successes, 95) << "camera contacts: " << contacts;
}

INSTANTIATE_TEST_SUITE_P(AirframesAndKinds, DemonstratorEpisodes,
                         ::testing::Combine(::testing::Values("x500", "crazyflie2"),
                                            ::testing::Values(DemonstratorParams::Kind::kDirect,
                                                              DemonstratorParams::Kind::kViaWaypoint)));

// Given the goal helper, then the goal lies on the plate normal through the top-surface centre,
// the lowest foot's depth plus the clearance above it.
TEST(Demonstrator, GoalAbovePlate) {
  physics::SceneParams scene;
  scene.plate_angle_rad = M_PI / 4;
  const physics::PlateFrame plate = physics::plate_frame(scene);
  const physics::Airframe airframe = physics::load_airframe_by_name("x500");
  const Eigen::Vector3d goal = physics::landing_point_W(airframe, plate, 0.1);
  const Eigen::Vector3d d = goal - plate.p_WP_W;
  EXPECT_NEAR(d.normalized().dot(plate.R_WP.col(2)), 1.0, 1e-12);
  EXPECT_NEAR(d.norm(), 0.2195 + 0.0075 + 0.1, 1e-12);  // x500 skid depth 0.227 m + clearance
}

TEST(Demonstrator, RejectsBadParams) {
  DemonstratorParams params;
  params.gain = 0.0;
  EXPECT_THROW(Demonstrator{params}, std::invalid_argument);
  params = DemonstratorParams{};
  params.waypoint_dz_lo_m = 2.0;
  EXPECT_THROW(Demonstrator{params}, std::invalid_argument);
}

}  // namespace
}  // namespace perch::control
