// The real-time watchdog without processes or DDS: when it trips (command age, a writer that lost
// liveliness after the newest command), when it does not (alive_writers() reading 0 before the
// reader learned of the writer), when it resumes, that the safe state flies a descent, and the
// hold before it: a late command is no longer replayed.
#include "twin/participants/safe_state_watchdog.h"

#include <chrono>

#include <gtest/gtest.h>

#include "control/geometric_controller.h"
#include "physics/airframe.h"

namespace perch::twin {
namespace {

using namespace std::chrono_literals;
using Change = SafeStateWatchdog::Change;

// hold_after = timeout: no hold, the trip alone (WatchdogHold below has the hold).
struct WatchdogTest : ::testing::Test {
  physics::Airframe airframe = physics::load_airframe_by_name("x500");
  SafeStateWatchdog watchdog{airframe, control::load_controller_params_by_name("x500"), SafeStateParams{0.1, 0.5, 0.1}};
  SafeStateWatchdog::Clock::time_point t0 = SafeStateWatchdog::Clock::now();
  physics::RigidBodyState state;
  WatchdogTest() { state.p_WB_W = {1.0, -2.0, 3.0}; }
};

TEST_F(WatchdogTest, FreshCommandsKeepItQuietAndAStaleOneTripsIt) {
  watchdog.command_arrived(t0, {0, 1});
  EXPECT_EQ(watchdog.update(t0 + 50ms, {0, 1}, state), Change::kNone);
  EXPECT_EQ(watchdog.update(t0 + 100ms, {0, 1}, state), Change::kNone);  // at the limit: still fresh
  EXPECT_FALSE(watchdog.safe());
  EXPECT_EQ(watchdog.update(t0 + 101ms, {0, 1}, state), Change::kEntered);
  EXPECT_TRUE(watchdog.safe());
  EXPECT_NE(watchdog.reason().find("ms old (limit 100 ms)"), std::string::npos) << watchdog.reason();
  // The descent holds the horizontal position where it tripped.
  EXPECT_EQ(watchdog.descent().hold_xy_W(), Eigen::Vector2d(1.0, -2.0));
  EXPECT_EQ(watchdog.update(t0 + 150ms, {0, 1}, state), Change::kNone);  // stays safe
  watchdog.command_arrived(t0 + 160ms, {0, 1});
  EXPECT_EQ(watchdog.update(t0 + 161ms, {0, 1}, state), Change::kResumed);
  EXPECT_FALSE(watchdog.safe());
}

TEST_F(WatchdogTest, LivelinessTripsOnlyWhenLostAfterTheNewestCommand) {
  // A reader that has not yet learned of the writer's liveliness reads 0 alive writers: no trip.
  watchdog.command_arrived(t0, {0, 0});
  EXPECT_EQ(watchdog.update(t0 + 1ms, {0, 0}, state), Change::kNone);
  // Lost since the newest command and none alive: trip, although the command is fresh.
  EXPECT_EQ(watchdog.update(t0 + 2ms, {1, 0}, state), Change::kEntered);
  EXPECT_NE(watchdog.reason().find("lost DDS liveliness"), std::string::npos) << watchdog.reason();
  // A writer alive again with a new command: resumed.
  watchdog.command_arrived(t0 + 3ms, {1, 1});
  EXPECT_EQ(watchdog.update(t0 + 4ms, {1, 1}, state), Change::kResumed);
  // Lost and regained (another writer alive): no trip.
  EXPECT_EQ(watchdog.update(t0 + 5ms, {2, 1}, state), Change::kNone);
}

TEST_F(WatchdogTest, NoCommandYetIsNotFreshAndResetForgetsTheLastOne) {
  EXPECT_EQ(watchdog.update(t0, {0, 1}, state), Change::kEntered);
  EXPECT_EQ(watchdog.reason(), "no rotor_command yet");
  watchdog.command_arrived(t0, {0, 1});
  EXPECT_EQ(watchdog.update(t0 + 1ms, {0, 1}, state), Change::kResumed);
  watchdog.reset();
  EXPECT_FALSE(watchdog.safe());
  EXPECT_EQ(watchdog.update(t0 + 2ms, {0, 1}, state), Change::kEntered);
}

TEST_F(WatchdogTest, SafeStateFliesADescentCommand) {
  state.p_WB_W = {0.0, 0.0, 5.0};
  ASSERT_EQ(watchdog.update(t0, {0, 1}, state), Change::kEntered);
  const control::RotorVector w = watchdog.descent_command(state, 0.002);
  ASSERT_EQ(w.size(), static_cast<Eigen::Index>(airframe.rotors.size()));
  for (Eigen::Index i = 0; i < w.size(); ++i) {
    EXPECT_TRUE(std::isfinite(w[i]));
    EXPECT_GE(w[i], airframe.rotor_speed_min_radps);
    EXPECT_LE(w[i], airframe.rotor_speed_max_radps);
  }
}

// Given a 20 ms hold-after and a 100 ms timeout, when the newest command ages, then it is
// replayed up to 20 ms, the hold flies from 20 ms to 100 ms (brake to a stop where it started),
// a fresh command ends the hold, and after 100 ms the safe state takes over from the hold.
TEST_F(WatchdogTest, ALateCommandStartsTheHoldAndAFreshOneEndsIt) {
  SafeStateWatchdog held(airframe, control::load_controller_params_by_name("x500"), SafeStateParams{0.1, 0.5, 0.02});
  held.command_arrived(t0, {0, 1});
  EXPECT_EQ(held.update(t0 + 20ms, {0, 1}, state), Change::kNone);  // at the limit: replayed
  EXPECT_FALSE(held.holding());
  EXPECT_EQ(held.update(t0 + 21ms, {0, 1}, state), Change::kHoldStarted);
  EXPECT_TRUE(held.holding());
  EXPECT_FALSE(held.safe());
  EXPECT_TRUE(held.descent().holding());
  EXPECT_EQ(held.descent().hold_xy_W(), Eigen::Vector2d(1.0, -2.0));
  EXPECT_EQ(held.update(t0 + 50ms, {0, 1}, state), Change::kNone);  // still holding
  held.command_arrived(t0 + 60ms, {0, 1});
  EXPECT_EQ(held.update(t0 + 61ms, {0, 1}, state), Change::kHoldEnded);
  EXPECT_FALSE(held.holding());
  // Late again, then stale: the hold, then the safe state (the descent, no longer the hold).
  EXPECT_EQ(held.update(t0 + 90ms, {0, 1}, state), Change::kHoldStarted);
  state.p_WB_W = {4.0, 5.0, 6.0};
  EXPECT_EQ(held.update(t0 + 161ms, {0, 1}, state), Change::kEntered);
  EXPECT_NE(held.reason().find("; held position for the last 71 ms"), std::string::npos) << held.reason();
  EXPECT_TRUE(held.safe());
  EXPECT_FALSE(held.holding());
  EXPECT_FALSE(held.descent().holding());
  EXPECT_EQ(held.descent().hold_xy_W(), Eigen::Vector2d(4.0, 5.0));  // the descent starts where it tripped
  // A writer that lost liveliness trips at once, with no hold first.
  held.command_arrived(t0 + 170ms, {0, 1});
  EXPECT_EQ(held.update(t0 + 171ms, {0, 1}, state), Change::kResumed);
  EXPECT_EQ(held.update(t0 + 172ms, {1, 0}, state), Change::kEntered);
  // Resumed on regained liveliness with a command already late: resumed straight into the hold.
  EXPECT_EQ(held.update(t0 + 200ms, {1, 1}, state), Change::kResumed);
  EXPECT_FALSE(held.safe());
  EXPECT_TRUE(held.holding());
}

// Given hold_after = command timeout (or more), then the newest command is replayed until the trip.
TEST_F(WatchdogTest, HoldAfterTheTimeoutNeverHolds) {
  watchdog.command_arrived(t0, {0, 1});
  for (int ms = 1; ms <= 100; ++ms) EXPECT_EQ(watchdog.update(t0 + ms * 1ms, {0, 1}, state), Change::kNone);
  EXPECT_FALSE(watchdog.holding());
  EXPECT_EQ(watchdog.update(t0 + 101ms, {0, 1}, state), Change::kEntered);
}

TEST(SafeStateWatchdog, RejectsABadTimeoutOrHoldAfter) {
  const physics::Airframe airframe = physics::load_airframe_by_name("x500");
  const control::GeometricControllerParams gains = control::load_controller_params_by_name("x500");
  EXPECT_THROW(SafeStateWatchdog(airframe, gains, SafeStateParams{0.0, 0.5}), std::invalid_argument);
  for (double bad : {-0.01, 0.0}) {
    try {
      SafeStateWatchdog(airframe, gains, SafeStateParams{0.1, 0.5, bad});
      ADD_FAILURE() << "hold-after " << bad << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("hold-after must be > 0 s"), std::string::npos) << e.what();
    }
  }
  EXPECT_NO_THROW(SafeStateWatchdog(airframe, gains, SafeStateParams{0.1, 0.5, 0.2}));  // no hold
}

}  // namespace
}  // namespace perch::twin
