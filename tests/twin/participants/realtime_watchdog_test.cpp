// Real-time clock and watchdog (design.md §6): killing the control participant puts the twin in
// its safe state (TWIN_MODE_SAFE, a controlled descent) within the command timeout plus one
// physics step and the DDS delivery; restarting control resumes normal flight.
#include <cstdlib>

#include <gtest/gtest.h>

#include "perch_msgs/DroneStatePubSubTypes.h"
#include "tests/twin/participants/participant_test_support.h"
#include "twin/dds/dds_convert.h"
#include "twin/dds/dds_endpoint.h"
#include "twin/dds/dds_names.h"
#include "twin/dds/dds_waiter.h"

namespace perch::twin {
namespace {

using namespace std::chrono_literals;
namespace msg = perch_msgs::msg::dds_;
using Clock = std::chrono::steady_clock;

// Newest drone state mode as the test sees it, and when it first saw a given mode.
class ModeWatcher {
 public:
  explicit ModeWatcher(DdsParticipant& p) : reader_(p, set_topic("rtw", kDroneStateTopic), "telemetry_reader") {
    waiter_.attach(reader_.data_condition());
  }
  /// Waits until a state with `mode` arrives; returns when it was seen, or nullopt on timeout.
  std::optional<Clock::time_point> wait_mode(std::uint8_t mode, std::chrono::milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    DroneStateMsg s;
    while (Clock::now() < deadline) {
      while (reader_.take(s) == TakeResult::kSample) {
        last_ = s;
        if (s.twin_mode() == mode) return Clock::now();
      }
      (void)waiter_.wait(20ms);
    }
    return std::nullopt;
  }
  /// Takes states for `duration`; false if one of them was not in `mode`.
  bool stay(std::uint8_t mode, std::chrono::milliseconds duration) {
    const auto deadline = Clock::now() + duration;
    DroneStateMsg s;
    bool all = true;
    while (Clock::now() < deadline) {
      while (reader_.take(s) == TakeResult::kSample) {
        last_ = s;
        all = all && s.twin_mode() == mode;
      }
      (void)waiter_.wait(20ms);
    }
    return all;
  }
  const DroneStateMsg& last() const { return last_; }

 private:
  DdsReader<msg::DroneState_PubSubType> reader_;
  DdsWaiter waiter_;
  DroneStateMsg last_;
};

TEST(RealtimeWatchdog, KillingControlTripsSafeStateAndRestartResumes) {
  // 0.25 s rather than the 0.1 s default: CI runs this beside CPU-heavy tests on 2 cores, and a
  // controller starved for 0.1 s would (rightly) trip the watchdog while it is still alive.
  constexpr double kCommandTimeoutS = 0.25;
  // A real-time set whose control gets killed runs UDP only, every participant of the domain
  // (this one and, through the environment, the children): see kUdpOnlyProfile.
  ASSERT_EQ(setenv("PERCH_DDS_PROFILE", kUdpOnlyProfile, 1), 0);
  DdsParticipant observer({test::test_domain_id(), "test_observer"});
  ModeWatcher watcher(observer);
  auto control = test::start_perch({"control", "--ns", "rtw", "--clock", "realtime", "--goal-offset", "0,0,4"});
  auto twin =
      test::start_perch({"twin", "--ns", "rtw", "--clock", "realtime", "--episodes", "1", "--start", "0,0,6",
                         "--time-limit", "60", "--no-stream", "--command-timeout", std::to_string(kCommandTimeoutS)});
  if (!watcher.wait_mode(msg::TWIN_MODE_REALTIME, 20s)) {
    control->terminate();
    twin->terminate();
    FAIL() << "no real-time state\n--- twin:\n" << twin->drain_output() << "--- control:\n" << control->drain_output();
  }
  // Fly normally for a moment, then crash the controller.
  if (watcher.wait_mode(msg::TWIN_MODE_SAFE, 500ms)) {
    control->terminate();
    twin->terminate();
    FAIL() << "safe state while control is up\n--- twin:\n"
           << twin->drain_output() << "--- control:\n"
           << control->drain_output();
  }
  const auto killed = Clock::now();
  control->kill_now();
  const auto safe = watcher.wait_mode(msg::TWIN_MODE_SAFE, 3s);
  ASSERT_TRUE(safe.has_value()) << twin->drain_output();
  const double trip_s = std::chrono::duration<double>(*safe - killed).count();
  // Stated bound (docs/dds.md): command timeout + 150 ms (one step, delivery, scheduling on a
  // loaded 2-core machine).
  EXPECT_LT(trip_s, kCommandTimeoutS + 0.15) << "watchdog tripped after " << trip_s << " s";
  // Controlled descent: whatever the drone did when control died (climbing, hovering or flying
  // down to the goal, depending on how far the flight got on a loaded machine), a second into the
  // safe state it sinks at the twin's safe_descent_mps (0.5 m/s), not falling, not climbing.
  EXPECT_TRUE(watcher.stay(msg::TWIN_MODE_SAFE, 1500ms)) << "left the safe state without control";
  EXPECT_NEAR(watcher.last().v_WB_W()[2], -0.5, 0.2) << twin->drain_output();

  control = test::start_perch({"control", "--ns", "rtw", "--clock", "realtime", "--goal-offset", "0,0,4"});
  if (!watcher.wait_mode(msg::TWIN_MODE_REALTIME, 20s)) {
    control->terminate();
    twin->terminate();
    FAIL() << "no real-time state after the restart\n--- twin:\n"
           << twin->drain_output() << "--- control:\n"
           << control->drain_output();
  }
  twin->terminate();
  const std::string log = twin->drain_output();
  EXPECT_NE(log.find("safe state"), std::string::npos) << log;
  EXPECT_NE(log.find("resumed"), std::string::npos) << log;
  // Between the kill and the trip the twin held position instead of replaying the last command
  // (the trip's log line says for how long).
  EXPECT_NE(log.find("; held position for the last"), std::string::npos) << log;
}

}  // namespace
}  // namespace perch::twin
