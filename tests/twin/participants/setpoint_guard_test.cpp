// The real-time control participant's setpoint guard (twin/participants/setpoint_guard.h): follow
// while setpoints come, brake (not latched) when one is late, hold (latched) when the policy is
// gone or the twin entered its safe state after the policy had flown.
#include "twin/participants/setpoint_guard.h"

#include <stdexcept>

#include <gtest/gtest.h>

namespace perch::twin {
namespace {

using Mode = SetpointGuard::Mode;
using Change = SetpointGuard::Change;

// dt 2 ms: brake after 0.1 s = 50 steps, hold after 0.25 s = 125 steps.
SetpointGuard guard() { return SetpointGuard({0.002, 0.1, 0.25}); }

const Eigen::Vector3d kA(1.0, 2.0, 3.0), kB(1.5, 2.5, 2.5), kC(2.0, 3.0, 2.0);

TEST(SetpointGuard, FollowsWhileSetpointsComeAtTheirTicks) {
  SetpointGuard g = guard();
  for (std::uint64_t k = 0; k < 1000; ++k) {
    EXPECT_EQ(g.update(k, k - k % 10, false, kA), Change::kNone);
    EXPECT_EQ(g.mode(), Mode::kFollow);
  }
}

TEST(SetpointGuard, ALateSetpointBrakesWhereTheBrakeBeganAndTheNextOneIsFollowed) {
  SetpointGuard g = guard();
  EXPECT_EQ(g.update(100, 100, false, kA), Change::kNone);
  EXPECT_EQ(g.update(150, 100, false, kA), Change::kNone);  // 0.100 s: not yet
  EXPECT_EQ(g.update(151, 100, false, kB), Change::kBrakeStarted);
  EXPECT_EQ(g.mode(), Mode::kBrake);
  EXPECT_EQ(g.rest_position_W(), kB);
  EXPECT_EQ(g.update(200, 100, false, kC), Change::kNone);
  EXPECT_EQ(g.rest_position_W(), kB) << "the brake flies to rest where it began, not where the drone is now";
  // A setpoint late by 0.2 s, then on time again: followed, not latched.
  EXPECT_EQ(g.update(201, 200, false, kC), Change::kBrakeEnded);
  EXPECT_EQ(g.mode(), Mode::kFollow);
  EXPECT_NEAR(g.last_brake_age_s(), 0.2, 1e-12);
  EXPECT_EQ(g.update(210, 210, false, kC), Change::kNone);
  EXPECT_EQ(g.mode(), Mode::kFollow);
}

TEST(SetpointGuard, ThePolicyGoneHoldsWhereTheBrakeBeganForTheRestOfTheEpisode) {
  SetpointGuard g = guard();
  EXPECT_EQ(g.update(100, 100, false, kA), Change::kNone);
  EXPECT_EQ(g.update(160, 100, false, kB), Change::kBrakeStarted);
  EXPECT_EQ(g.update(225, 100, false, kC), Change::kNone);  // 0.25 s: not yet
  EXPECT_EQ(g.update(226, 100, false, kC), Change::kHeld);
  EXPECT_EQ(g.mode(), Mode::kHold);
  EXPECT_EQ(g.rest_position_W(), kB);
  EXPECT_NE(g.reason().find("no policy setpoint for 250 ms"), std::string::npos) << g.reason();
  // A policy that speaks again is not followed this episode.
  EXPECT_EQ(g.update(230, 230, false, kC), Change::kNone);
  EXPECT_EQ(g.mode(), Mode::kHold);
  EXPECT_EQ(g.rest_position_W(), kB);
  // The next episode follows it again.
  g.reset();
  EXPECT_EQ(g.mode(), Mode::kFollow);
  EXPECT_TRUE(g.reason().empty());
  EXPECT_EQ(g.update(0, 0, false, kA), Change::kNone);
  EXPECT_EQ(g.mode(), Mode::kFollow);
}

TEST(SetpointGuard, AJumpPastTheTimeoutHoldsWhereTheDroneIs) {
  // A control participant stopped and continued sees the whole gap at once: no brake first.
  SetpointGuard g = guard();
  EXPECT_EQ(g.update(100, 100, false, kA), Change::kNone);
  EXPECT_EQ(g.update(2100, 100, false, kC), Change::kHeld);
  EXPECT_EQ(g.rest_position_W(), kC);
}

TEST(SetpointGuard, TheTwinsSafeStateAfterThePolicyFlewHolds) {
  SetpointGuard g = guard();
  EXPECT_EQ(g.update(100, 100, false, kA), Change::kNone);
  EXPECT_EQ(g.update(110, 110, true, kB), Change::kHeld) << "setpoints still fresh, but the twin was in its safe state";
  EXPECT_EQ(g.mode(), Mode::kHold);
  EXPECT_EQ(g.rest_position_W(), kB);
  EXPECT_NE(g.reason().find("safe state"), std::string::npos) << g.reason();
}

TEST(SetpointGuard, TheTwinsSafeStateBeforeThePolicyFlewDoesNotHold) {
  // At an episode's start the twin is in its safe state ("no rotor_command yet") until control's
  // first answer arrives; a policy setpoint can come first.
  SetpointGuard g = guard();
  EXPECT_EQ(g.update(3, 0, true, kA), Change::kNone);
  EXPECT_EQ(g.update(4, 0, true, kA), Change::kNone);
  EXPECT_EQ(g.mode(), Mode::kFollow);
  EXPECT_EQ(g.update(5, 0, false, kA), Change::kNone);
  EXPECT_EQ(g.update(6, 0, true, kA), Change::kHeld);
}

TEST(SetpointGuard, HoldNowHoldsForTheRestOfTheEpisode) {
  SetpointGuard g = guard();
  g.hold_now(kB, "joined episode 3 at step 900, mid-flight");
  EXPECT_EQ(g.mode(), Mode::kHold);
  EXPECT_EQ(g.rest_position_W(), kB);
  EXPECT_EQ(g.update(901, 900, false, kC), Change::kNone) << "fresh setpoints do not end it";
  EXPECT_EQ(g.mode(), Mode::kHold);
  EXPECT_EQ(g.reason(), "joined episode 3 at step 900, mid-flight");
  g.reset();
  EXPECT_EQ(g.mode(), Mode::kFollow);
}

TEST(SetpointGuard, ABrakeAfterAtOrPastTheTimeoutNeverBrakes) {
  SetpointGuard g({0.002, 0.25, 0.25});
  EXPECT_EQ(g.update(100, 100, false, kA), Change::kNone);
  EXPECT_EQ(g.update(200, 100, false, kB), Change::kNone);
  EXPECT_EQ(g.mode(), Mode::kFollow);
  EXPECT_EQ(g.update(226, 100, false, kC), Change::kHeld);
  EXPECT_EQ(g.rest_position_W(), kC);
}

TEST(SetpointGuard, BadParametersAreNamed) {
  const auto message = [](SetpointGuardParams p) {
    try {
      SetpointGuard g(p);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message({0.0, 0.1, 0.25}).find("dt must be > 0 s, got 0"), std::string::npos);
  EXPECT_NE(message({0.002, -1.0, 0.25}).find("brake-after must be > 0 s, got -1"), std::string::npos);
  EXPECT_NE(message({0.002, 0.1, 0.0}).find("setpoint timeout must be > 0 s, got 0"), std::string::npos);
}

}  // namespace
}  // namespace perch::twin
