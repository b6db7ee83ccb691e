// The px4-sim vehicle without DDS: hover in Position mode, offboard setpoints flown, the offboard-
// loss fallback holding position, auto land, and the forced disarm that drops the vehicle.
#include "twin/px4/px4_vehicle.h"

#include <gtest/gtest.h>

namespace perch::twin::px4 {
namespace {

// A setpoint at p, no feed-forward, yaw 0.
control::PositionSetpoint at(const Eigen::Vector3d& p) {
  control::PositionSetpoint sp;
  sp.p_des_W = p;
  return sp;
}

struct Sim {
  physics::Airframe airframe = physics::load_airframe_by_name("x500_perch");
  Px4VehicleOptions options;
  std::unique_ptr<Px4Vehicle> vehicle;
  Sim() {
    options.twin.time_limit_s = 60.0;
    vehicle = std::make_unique<Px4Vehicle>(airframe, physics::SceneParams{}, options);
    physics::RigidBodyState s0;
    s0.p_WB_W = Eigen::Vector3d(0.0, 1.0, 2.0);
    s0.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ()));
    vehicle->reset(s0, physics::DynamicsParams{}, 0.3, 100.0);
  }
  // Runs `seconds` with heartbeats at 20 Hz while `heartbeat`.
  void run(double seconds, bool heartbeat) {
    const int steps = static_cast<int>(seconds / options.twin.dt_s);
    for (int i = 0; i < steps; ++i) {
      if (heartbeat && i % 25 == 0) vehicle->on_offboard_heartbeat(true, false);
      ASSERT_NE(vehicle->step(), physics::StepStatus::kDiverged);
    }
  }
  double yaw() const {
    const Eigen::Vector3d x = vehicle->twin().state().q_WB * Eigen::Vector3d::UnitX();
    return std::atan2(x.y(), x.x());
  }
};

// Given a reset hover, when nothing is commanded for 3 s, then Position mode holds the start
// position (2 cm) and heading, and the vehicle clock runs on from the given boot time.
TEST(Px4Vehicle, PositionModeHolds) {
  Sim s;
  s.run(3.0, false);
  EXPECT_LT((s.vehicle->twin().state().p_WB_W - Eigen::Vector3d(0, 1, 2)).norm(), 0.02);
  EXPECT_NEAR(s.yaw(), 1.0, 0.01);
  EXPECT_NEAR(s.vehicle->clock_s(), 103.0, 0.01);
  EXPECT_EQ(s.vehicle->commander().nav_state(), NavState::kPosCtl);
  EXPECT_FALSE(s.vehicle->landed());
}

// Given offboard engaged with a setpoint 1 m up and yaw 0, when flown for 6 s, then it gets there;
// when the heartbeat stops, then after COM_OF_LOSS_T it holds where it was (Position mode).
TEST(Px4Vehicle, FliesOffboardAndFailsSafe) {
  Sim s;
  s.run(1.0, true);
  ASSERT_TRUE(s.vehicle->on_command(kCmdDoSetMode, 1.0f, kCustomMainModeOffboard).accepted);
  const control::PositionSetpoint sp = at(Eigen::Vector3d(0, 1, 3));
  ASSERT_TRUE(s.vehicle->on_trajectory_setpoint(sp));
  s.run(6.0, true);
  EXPECT_LT((s.vehicle->twin().state().p_WB_W - sp.p_des_W).norm(), 0.05);
  EXPECT_NEAR(s.yaw(), 0.0, 0.03);
  // A setpoint 3 m sideways, and the heartbeat stops: PX4 falls back 1 s later and holds there.
  ASSERT_TRUE(s.vehicle->on_trajectory_setpoint(at(Eigen::Vector3d(3, 1, 3))));
  s.run(0.9, false);
  EXPECT_EQ(s.vehicle->commander().nav_state(), NavState::kOffboard);
  s.run(0.2, false);
  ASSERT_EQ(s.vehicle->commander().nav_state(), NavState::kPosCtl);
  ASSERT_TRUE(s.vehicle->commander().failsafe());
  const Eigen::Vector3d at_fallback = s.vehicle->twin().state().p_WB_W;
  s.run(6.0, false);
  // Position mode brakes and holds near the point of the fallback (PX4 holds where it stopped).
  EXPECT_LT((s.vehicle->twin().state().p_WB_W - at_fallback).norm(), 1.0);
  EXPECT_LT(s.vehicle->twin().state().v_WB_W.norm(), 0.05);
  EXPECT_FALSE(s.vehicle->on_trajectory_setpoint(at(Eigen::Vector3d(NAN, 0, 0))));
}

// Given Land mode, when it runs, then the vehicle descends at about MPC_LAND_SPEED, the land
// detector says landed on the ground, and the vehicle disarms itself 2 s later.
TEST(Px4Vehicle, LandsAndDisarms) {
  Sim s;
  ASSERT_TRUE(s.vehicle->on_command(kCmdNavLand, 0.0f, 0.0f).accepted);
  s.run(1.5, false);
  EXPECT_NEAR(s.vehicle->twin().state().v_WB_W.z(), -0.7, 0.1);
  s.run(6.0, false);
  EXPECT_TRUE(s.vehicle->landed());
  EXPECT_FALSE(s.vehicle->commander().armed());
}

// Given a forced disarm in the air, then the motors stop at once and the vehicle falls.
TEST(Px4Vehicle, ForcedDisarmDrops) {
  Sim s;
  ASSERT_TRUE(s.vehicle->on_command(kCmdArmDisarm, 0.0f, kForceDisarmCode).accepted);
  s.run(0.3, false);
  EXPECT_LT(s.vehicle->twin().state().v_WB_W.z(), -2.0);
}

}  // namespace
}  // namespace perch::twin::px4

namespace perch::twin::px4 {
namespace {

// Given PX4 parameter names and values in PX4's units, when set, then they land in the right
// field (degrees converted); an unknown name is refused, naming it.
TEST(Px4Vehicle, ParametersByPx4Name) {
  Px4VehicleOptions o;
  set_px4_parameter(o, "MPC_TILTMAX_AIR", 60.0);
  set_px4_parameter(o, "MC_PITCHRATE_P", 0.2);
  set_px4_parameter(o, "COM_OBL_RC_ACT", 4.0);
  EXPECT_NEAR(o.controller.tilt_max_rad, M_PI / 3.0, 1e-12);
  EXPECT_DOUBLE_EQ(o.controller.rate_p.y(), 0.2);
  EXPECT_EQ(o.commander.offboard_loss_action, 4);
  EXPECT_NO_THROW(o.validate());
  try {
    set_px4_parameter(o, "MPC_XY_CRUISE", 5.0);
    FAIL() << "unknown parameter accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("MPC_XY_CRUISE"), std::string::npos);
  }
  set_px4_parameter(o, "MPC_TILTMAX_AIR", 95.0);
  EXPECT_THROW(o.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace perch::twin::px4
