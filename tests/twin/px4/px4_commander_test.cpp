// PX4's commander rules as px4-sim models them: the offboard signal, mode switches and arming that
// need it, the offboard-loss fallback and its recovery, disarm rules and auto-disarm.
#include "twin/px4/px4_commander.h"

#include <gtest/gtest.h>

namespace perch::twin::px4 {
namespace {

// Given no heartbeat, when offboard mode is asked for, then it is refused with the reason; given
// heartbeats, it is accepted and the vehicle is in OFFBOARD.
TEST(Px4Commander, OffboardNeedsTheSignal) {
  Commander c(CommanderParams{}, true, NavState::kPosCtl);
  CommandResult r = c.on_command(0.0, kCmdDoSetMode, 1.0f, kCustomMainModeOffboard, false);
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("no offboard signal"), std::string::npos) << r.reason;
  EXPECT_EQ(c.nav_state(), NavState::kPosCtl);
  for (double t = 0.0; t < 1.0; t += 0.05) c.on_offboard_heartbeat(t, true, false);
  r = c.on_command(1.0, kCmdDoSetMode, 1.0f, kCustomMainModeOffboard, false);
  EXPECT_TRUE(r.accepted) << r.reason;
  EXPECT_EQ(c.nav_state(), NavState::kOffboard);
  EXPECT_EQ(c.user_intention(), NavState::kOffboard);
  EXPECT_FALSE(c.failsafe());
}

// Given OFFBOARD, when the heartbeat stops, then COM_OF_LOSS_T (1 s) later the running mode falls
// back to Position mode with failsafe set, the intention stays OFFBOARD, and the vehicle returns
// to OFFBOARD when the heartbeat comes back; COM_OBL_RC_ACT 4 lands instead.
TEST(Px4Commander, OffboardLossFallsBackAndRecovers) {
  for (int action : {0, 4}) {
    CommanderParams p;
    p.offboard_loss_action = action;
    Commander c(p, true, NavState::kPosCtl);
    c.on_offboard_heartbeat(0.0, true, false);
    ASSERT_TRUE(c.on_command(0.1, kCmdDoSetMode, 1.0f, kCustomMainModeOffboard, false).accepted);
    c.update(0.99, false);
    EXPECT_EQ(c.nav_state(), NavState::kOffboard);
    c.update(1.01, false);
    EXPECT_EQ(c.nav_state(), action == 0 ? NavState::kPosCtl : NavState::kAutoLand);
    EXPECT_TRUE(c.failsafe());
    EXPECT_EQ(c.user_intention(), NavState::kOffboard);
    EXPECT_DOUBLE_EQ(c.last_change_s(), 1.01);
    c.on_offboard_heartbeat(2.0, true, false);
    c.update(2.0, false);
    EXPECT_EQ(c.nav_state(), NavState::kOffboard);
    EXPECT_FALSE(c.failsafe());
  }
}

// Given heartbeats that ask for velocity or attitude control, when they arrive, then they do not
// keep the signal (px4-sim flies position control only) and are counted.
TEST(Px4Commander, OnlyPositionHeartbeatsCount) {
  Commander c(CommanderParams{}, true, NavState::kPosCtl);
  c.on_offboard_heartbeat(0.0, false, true);
  c.on_offboard_heartbeat(0.1, true, true);
  EXPECT_FALSE(c.offboard_signal(0.2));
  EXPECT_EQ(c.heartbeats_rejected(), 2u);
}

// Given an armed vehicle in the air, when a plain disarm comes, then it is refused; a forced one
// (21196) is accepted; on the ground a plain one is; landed for COM_DISARM_LAND disarms by itself.
TEST(Px4Commander, DisarmRules) {
  Commander c(CommanderParams{}, true, NavState::kPosCtl);
  CommandResult r = c.on_command(0.0, kCmdArmDisarm, 0.0f, 0.0f, false);
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("not landed"), std::string::npos) << r.reason;
  EXPECT_TRUE(c.on_command(0.1, kCmdArmDisarm, 0.0f, kForceDisarmCode, false).accepted);
  EXPECT_FALSE(c.armed());
  EXPECT_TRUE(c.on_command(0.2, kCmdArmDisarm, 1.0f, 0.0f, true).accepted);
  EXPECT_TRUE(c.armed());
  c.update(1.0, true);
  c.update(2.9, true);
  EXPECT_TRUE(c.armed());
  c.update(3.0, true);
  EXPECT_FALSE(c.armed());

  Commander off(CommanderParams{}, false, NavState::kPosCtl);
  off.on_offboard_heartbeat(0.0, true, false);
  ASSERT_TRUE(off.on_command(0.1, kCmdDoSetMode, 1.0f, kCustomMainModeOffboard, true).accepted);
  r = off.on_command(5.0, kCmdArmDisarm, 1.0f, 0.0f, true);  // signal lost 4 s ago
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("no offboard signal"), std::string::npos) << r.reason;
}

// Given bad parameters or unknown commands, then they are refused, naming the PX4 parameter.
TEST(Px4Commander, RefusesWhatIsNotModelled) {
  CommanderParams p;
  p.offboard_loss_action = 3;
  try {
    p.validate();
    FAIL() << "COM_OBL_RC_ACT 3 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("COM_OBL_RC_ACT"), std::string::npos);
  }
  Commander c(CommanderParams{}, true, NavState::kPosCtl);
  EXPECT_FALSE(c.on_command(0.0, 511, 0.0f, 0.0f, false).accepted);
  EXPECT_FALSE(c.on_command(0.0, kCmdDoSetMode, 1.0f, 4.0f, false).accepted);
  EXPECT_TRUE(c.on_command(0.0, kCmdNavLand, 0.0f, 0.0f, false).accepted);
  EXPECT_EQ(c.nav_state(), NavState::kAutoLand);
}

}  // namespace
}  // namespace perch::twin::px4
