// The real-time watchdog without processes or DDS: when it trips (command age, a writer that lost
// liveliness after the newest command), when it does not (alive_writers() reading 0 before the
// reader learned of the writer), when it resumes, and that the safe state flies a descent.
#include "twin/participants/safe_state_watchdog.h"

#include <chrono>

#include <gtest/gtest.h>

#include "control/geometric_controller.h"
#include "physics/airframe.h"

namespace perch::twin {
namespace {

using namespace std::chrono_literals;
using Change = SafeStateWatchdog::Change;

struct WatchdogTest : ::testing::Test {
  physics::Airframe airframe = physics::load_airframe_by_name("x500");
  SafeStateWatchdog watchdog{airframe, control::load_controller_params_by_name("x500"), SafeStateParams{0.1, 0.5}};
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

TEST(SafeStateWatchdog, RejectsABadTimeout) {
  const physics::Airframe airframe = physics::load_airframe_by_name("x500");
  EXPECT_THROW(SafeStateWatchdog(airframe, control::load_controller_params_by_name("x500"), SafeStateParams{0.0, 0.5}),
               std::invalid_argument);
}

}  // namespace
}  // namespace perch::twin
