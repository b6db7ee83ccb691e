// `perch px4-bridge` over loopback DDS (random domain per run): this test process plays PX4 (a fake
// uxrce_dds_client: VehicleOdometry_ and VehicleStatus_ out with PX4's writer QoS,
// TrajectorySetpoint_ / OffboardControlMode_ in with PX4's reader QoS) and the policy
// (PositionSetpoint_ out, DroneState_ in, with the profiles a perch set uses); the bridge runs as a
// child process. The flight through px4-sim is tests/twin/px4/px4_sim_test.cpp; no real PX4 is
// involved (docs/px4.md says what that leaves untested).
#include <atomic>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <numbers>
#include <thread>

#include <gtest/gtest.h>

#include "perch_msgs/DroneStatePubSubTypes.h"
#include "perch_msgs/LandingGoalPubSubTypes.h"
#include "perch_msgs/PositionSetpointPubSubTypes.h"
#include "px4_msgs/OffboardControlModePubSubTypes.h"
#include "px4_msgs/TrajectorySetpointPubSubTypes.h"
#include "px4_msgs/VehicleOdometryPubSubTypes.h"
#include "px4_msgs/VehicleStatusPubSubTypes.h"
#include "tests/twin/participants/participant_test_support.h"
#include "tests/twin/px4/known_odometry.h"
#include "twin/dds/dds_convert.h"
#include "twin/dds/dds_endpoint.h"
#include "twin/dds/dds_names.h"
#include "twin/px4/px4_bridge.h"

namespace perch::twin {
namespace {

using namespace std::chrono_literals;
namespace msg = perch_msgs::msg::dds_;
namespace px4msg = px4_msgs::msg::dds_;
using Clock = std::chrono::steady_clock;
constexpr double kPi = std::numbers::pi;

using test::known_odometry;

// PX4's side: odometry and vehicle status out (published every 10 ms by a thread while running),
// setpoints and the heartbeat in, each received sample with the time it arrived.
class FakePx4 {
 public:
  FakePx4(DdsParticipant& p, const std::string& px4_ns)
      : odometry_(p, px4_topic(px4_ns, "out", "vehicle_odometry"), "px4_writer"),
        status_(p, px4_topic(px4_ns, "out", "vehicle_status"), "px4_writer"),
        trajectory_(p, px4_topic(px4_ns, "in", "trajectory_setpoint"), "px4_reader"),
        offboard_(p, px4_topic(px4_ns, "in", "offboard_control_mode"), "px4_reader") {}
  ~FakePx4() { stop(); }

  /// Publishes `next` (then its successors, timestamps advancing) every 10 ms until stop().
  void start(const px4msg::VehicleOdometry_& first) {
    next_ = first;
    running_ = true;
    thread_ = std::thread([this] {
      while (running_) {
        {
          std::lock_guard lock(mutex_);
          (void)odometry_.write(next_);
          (void)status_.write(status_msg_);
          next_.timestamp(next_.timestamp() + 10'000);
          next_.timestamp_sample(next_.timestamp_sample() + 10'000);
        }
        std::this_thread::sleep_for(10ms);
      }
    });
  }
  void set(const px4msg::VehicleOdometry_& o) {
    std::lock_guard lock(mutex_);
    const auto t = next_.timestamp();
    next_ = o;
    next_.timestamp(t);
    next_.timestamp_sample(t);
  }
  /// The vehicle status published from now on: armed, nav_state (2 Position, 14 offboard).
  void set_status(bool armed, std::uint8_t nav_state) {
    std::lock_guard lock(mutex_);
    status_msg_.arming_state(armed ? 2 : 1);
    status_msg_.nav_state(nav_state);
    status_msg_.nav_state_user_intention(nav_state);
  }
  void stop() {
    running_ = false;
    if (thread_.joinable()) thread_.join();
  }

  struct Received {
    std::vector<std::pair<Clock::time_point, px4msg::TrajectorySetpoint_>> trajectory;
    std::vector<std::pair<Clock::time_point, px4msg::OffboardControlMode_>> heartbeats;
  };
  /// Takes everything that arrived since the last call.
  void drain(Received& r) {
    px4msg::TrajectorySetpoint_ t;
    while (trajectory_.take(t) == TakeResult::kSample) r.trajectory.emplace_back(Clock::now(), t);
    px4msg::OffboardControlMode_ m;
    while (offboard_.take(m) == TakeResult::kSample) r.heartbeats.emplace_back(Clock::now(), m);
  }
  [[nodiscard]] bool matched() const {
    return odometry_.matched_readers() > 0 && status_.matched_readers() > 0 && trajectory_.matched_writers() > 0 &&
           offboard_.matched_writers() > 0;
  }

 private:
  DdsWriter<px4msg::VehicleOdometry_PubSubType> odometry_;
  DdsWriter<px4msg::VehicleStatus_PubSubType> status_;
  DdsReader<px4msg::TrajectorySetpoint_PubSubType> trajectory_;
  DdsReader<px4msg::OffboardControlMode_PubSubType> offboard_;
  std::mutex mutex_;
  px4msg::VehicleOdometry_ next_;
  px4msg::VehicleStatus_ status_msg_;  // disarmed until set_status
  std::atomic<bool> running_{false};
  std::thread thread_;
};

// Collects every DroneState_ the bridge publishes.
struct StateLog {
  explicit StateLog(DdsParticipant& p, const std::string& ns)
      : reader(p, set_topic(ns, kDroneStateTopic), "flight_reader") {}
  void drain() {
    DroneStateMsg s;
    while (reader.take(s) == TakeResult::kSample) states.push_back(s);
  }
  DdsReader<msg::DroneState_PubSubType> reader;
  std::vector<DroneStateMsg> states;
};

std::string wait_output(ChildProcess& bridge) {
  (void)bridge.terminate();
  return bridge.drain_output();
}

// Given PX4 in OFFBOARD (armed) publishing a known pose, when the bridge's alignment times out (the
// fake vehicle moves and turns, so it never settles), then episode 1 starts: its goal is latched
// and every odometry sample is republished in perch's frames with the episode clock from 0.
TEST(Px4Bridge, OdometryBecomesDroneStateInEnuFluAndMalformedOdometryIsRejected) {
  DdsParticipant p({test::test_domain_id(), "test_px4_bridge_odometry"});
  FakePx4 px4(p, "uav_1");  // namespaced PX4: rt/uav_1/fmu/...
  StateLog log(p, "pb0");
  DdsReader<msg::LandingGoal_PubSubType> goals(p, set_topic("pb0", kLandingGoalTopic), "latched_reader");
  // A live setpoint writer: the bridge's heartbeat (without which no episode may run) needs a policy.
  DdsWriter<msg::PositionSetpoint_PubSubType> policy(p, set_topic("pb0", kPositionSetpointTopic), "flight_writer");
  auto bridge = test::start_perch({"px4-bridge", "--ns", "pb0", "--px4-ns", "uav_1", "--origin-enu", "0,-2,0", "--goal",
                                   "0,-1.75,1.875", "--plate-angle", "0.5", "--align-timeout", "0.2"});
  ASSERT_TRUE(test::eventually(
      [&] { return px4.matched() && log.reader.matched_writers() > 0 && policy.matched_readers() > 0; }, 20s))
      << wait_output(*bridge);

  // Before OFFBOARD nothing is published on perch's side; then the episode starts.
  px4.start(known_odometry(5'000'000));
  std::this_thread::sleep_for(300ms);
  log.drain();
  EXPECT_TRUE(log.states.empty()) << "drone_state before any episode";
  px4.set_status(true, 14);
  ASSERT_TRUE(test::eventually(
      [&] {
        log.drain();
        return log.states.size() >= 3;
      },
      10s))
      << wait_output(*bridge);

  // The landing goal given on the command line is latched for episode 1: at rest, z along the normal.
  msg::LandingGoal_ g;
  ASSERT_TRUE(test::eventually([&] { return goals.take(g) == TakeResult::kSample; }, 10s)) << wait_output(*bridge);
  EXPECT_EQ(g.episode_id(), 1u);
  EXPECT_EQ(g.p_W(), (std::array<double, 3>{0.0, -1.75, 1.875}));
  EXPECT_EQ(g.v_W(), (std::array<double, 3>{0.0, 0.0, 0.0}));
  EXPECT_NEAR(g.z_axis_W()[1], std::sin(0.5), 1e-15);
  EXPECT_NEAR(g.z_axis_W()[2], std::cos(0.5), 1e-15);
  EXPECT_EQ(g.plate_angle_rad(), 0.5);

  const DroneStateMsg& s = log.states.front();
  // p: NED (2, 1, −3) → ENU (1, 2, 3) → + origin (0, −2, 0).
  EXPECT_NEAR(s.p_WB_W()[0], 1.0, 1e-9);
  EXPECT_NEAR(s.p_WB_W()[1], 0.0, 1e-9);
  EXPECT_NEAR(s.p_WB_W()[2], 3.0, 1e-9);
  // Heading east in NED = ENU yaw 0, level: the identity quaternion [1, 0, 0, 0].
  EXPECT_NEAR(s.q_WB()[0], 1.0, 1e-6);
  EXPECT_NEAR(s.q_WB()[1], 0.0, 1e-6);
  EXPECT_NEAR(s.q_WB()[2], 0.0, 1e-6);
  EXPECT_NEAR(s.q_WB()[3], 0.0, 1e-6);
  // v: NED (0.5, −0.25, 0.125) → ENU (−0.25, 0.5, −0.125); ω: FRD (1/16, 1/8, 1/2) → FLU (1/16, −1/8, −1/2).
  EXPECT_NEAR(s.v_WB_W()[0], -0.25, 1e-9);
  EXPECT_NEAR(s.v_WB_W()[1], 0.5, 1e-9);
  EXPECT_NEAR(s.v_WB_W()[2], -0.125, 1e-9);
  EXPECT_NEAR(s.w_WB_B()[0], 0.0625, 1e-9);
  EXPECT_NEAR(s.w_WB_B()[1], -0.125, 1e-9);
  EXPECT_NEAR(s.w_WB_B()[2], -0.5, 1e-9);
  EXPECT_EQ(s.twin_mode(), msg::TWIN_MODE_REALTIME);
  EXPECT_EQ(s.episode_id(), 1u);
  EXPECT_EQ(s.rotor_speed_radps().size(), 4u);
  EXPECT_FALSE(s.in_contact());
  // Time follows PX4's timestamp_sample (10 ms apart here); the step is the twin's physics step
  // (2 ms) for that time: 5 steps per sample.
  EXPECT_EQ(log.states[0].step(), 0u);
  EXPECT_EQ(log.states[1].step(), static_cast<std::uint64_t>(std::llround(log.states[1].time_s() / 0.002)));
  const double dt_s = log.states[1].time_s() - log.states[0].time_s();  // 0.01 unless a sample was lost
  EXPECT_GT(dt_s, 0.0);
  EXPECT_NEAR(std::remainder(dt_s, 0.01), 0.0, 1e-9);
  EXPECT_EQ(check(s, 4), "");

  // When PX4 sends malformed odometry (unknown position, zero quaternion), then nothing of it is
  // forwarded, the bridge says why and keeps running.
  auto bad = known_odometry(0);
  bad.position({std::nanf(""), 1.0f, -3.0f});
  px4.set(bad);
  std::this_thread::sleep_for(150ms);
  bad = known_odometry(0);
  bad.q({0.0f, 0.0f, 0.0f, 0.0f});
  px4.set(bad);
  std::this_thread::sleep_for(150ms);
  auto moved = known_odometry(0);
  moved.position({4.0f, 1.0f, -3.0f});  // 2 m further north: y_W = 2
  px4.set(moved);
  ASSERT_TRUE(test::eventually(
      [&] {
        log.drain();
        return std::abs(log.states.back().p_WB_W()[1] - 2.0) < 1e-9;
      },
      10s))
      << wait_output(*bridge);
  px4.stop();
  for (const DroneStateMsg& st : log.states) {
    ASSERT_EQ(check(st, 4), "") << "step " << st.step();
    const double y = st.p_WB_W()[1];
    EXPECT_TRUE(std::abs(y - 0.0) < 1e-9 || std::abs(y - 2.0) < 1e-9) << "step " << st.step() << " y " << y;
  }
  for (std::size_t i = 1; i < log.states.size(); ++i) {
    EXPECT_GT(log.states[i].step(), log.states[i - 1].step());
    EXPECT_GT(log.states[i].time_s(), log.states[i - 1].time_s());
  }
  ASSERT_FALSE(bridge->poll().has_value()) << "the bridge died on malformed odometry";
  const std::string out = wait_output(*bridge);
  EXPECT_NE(out.find("position[0] is"), std::string::npos) << out;
  EXPECT_NE(out.find("q has norm 0"), std::string::npos) << out;
  EXPECT_NE(out.find("rejected sample"), std::string::npos) << out;
  EXPECT_NE(out.find("heading not aligned after"), std::string::npos) << out;
  EXPECT_NE(out.find("episode 1 started"), std::string::npos) << out;
}

// Given a policy participant and PX4 in Position mode, then the bridge streams the heartbeat with a
// hold setpoint where the vehicle is (so PX4 may be switched to offboard at any time); once PX4 is
// in OFFBOARD and the episode runs, the policy's setpoints reach PX4 in NED, and the heartbeat stops
// when they go stale.
TEST(Px4Bridge, SetpointsBecomeNedTrajectorySetpointsWithAHeartbeatThatStopsWhenStale) {
  constexpr double kTimeoutS = 0.3;
  DdsParticipant p({test::test_domain_id(), "test_px4_bridge_setpoints"});
  FakePx4 px4(p, "");
  StateLog log(p, "pb1");
  DdsWriter<msg::PositionSetpoint_PubSubType> setpoints(p, set_topic("pb1", kPositionSetpointTopic), "flight_writer");
  auto bridge = test::start_perch({"px4-bridge", "--ns", "pb1", "--origin-enu", "0,-2,0", "--setpoint-timeout",
                                   std::to_string(kTimeoutS), "--align-timeout", "0.2"});
  ASSERT_TRUE(test::eventually([&] { return px4.matched() && setpoints.matched_readers() > 0; }, 20s))
      << wait_output(*bridge);
  px4.set_status(true, 2);               // armed, Position mode
  px4.start(known_odometry(1'000'000));  // fresh odometry throughout
  FakePx4::Received rx;
  ASSERT_TRUE(test::eventually(
      [&] {
        px4.drain(rx);
        return rx.heartbeats.size() >= 3 && !rx.trajectory.empty();
      },
      10s))
      << wait_output(*bridge);
  // The hold setpoint: the vehicle's own NED position (2, 1, −3) and heading (east, π/2).
  const px4msg::TrajectorySetpoint_& hold = rx.trajectory.back().second;
  EXPECT_NEAR(hold.position()[0], 2.0f, 1e-5);
  EXPECT_NEAR(hold.position()[1], 1.0f, 1e-5);
  EXPECT_NEAR(hold.position()[2], -3.0f, 1e-5);
  EXPECT_NEAR(hold.yaw(), kPi / 2, 1e-5);
  log.drain();
  EXPECT_TRUE(log.states.empty()) << "drone_state before the episode";

  px4.set_status(true, 14);  // the pilot engages OFFBOARD
  ASSERT_TRUE(test::eventually(
      [&] {
        log.drain();
        return !log.states.empty();
      },
      10s))
      << wait_output(*bridge);

  rx = {};
  // A malformed setpoint (NaN position) is rejected: it never reaches PX4.
  PositionSetpointMsg sp;
  sp.episode_id(1);
  sp.p_des_W({std::nan(""), -2.0, 3.0});
  ASSERT_TRUE(setpoints.write(sp));
  std::this_thread::sleep_for(100ms);
  px4.drain(rx);
  for (const auto& [when, tr] : rx.trajectory) EXPECT_TRUE(std::isfinite(tr.position()[0]));

  // Given setpoints at 50 Hz for 1 s, then PX4 gets them in NED and a position-control heartbeat ≥ 10 Hz.
  const auto send_for = [&](std::chrono::milliseconds how_long) {
    const auto end = Clock::now() + how_long;
    std::uint64_t step = 0;
    while (Clock::now() < end) {
      sp.step(step++);
      sp.p_des_W({0.5, -2.0, 3.0});
      sp.v_des_W({0.0, 0.25, -0.5});
      sp.yaw_des_rad(0.3);
      (void)setpoints.write(sp);
      std::this_thread::sleep_for(20ms);
      px4.drain(rx);
    }
  };
  send_for(1000ms);
  const auto stopped = Clock::now();
  ASSERT_GE(rx.trajectory.size(), 10u) << wait_output(*bridge);
  const px4msg::TrajectorySetpoint_& t = rx.trajectory.back().second;
  // p_W − origin = (0.5, 0, 3) ENU → NED (0, 0.5, −3); v (0, 0.25, −0.5) ENU → NED (0.25, 0, 0.5).
  EXPECT_FLOAT_EQ(t.position()[0], 0.0f);
  EXPECT_FLOAT_EQ(t.position()[1], 0.5f);
  EXPECT_FLOAT_EQ(t.position()[2], -3.0f);
  EXPECT_FLOAT_EQ(t.velocity()[0], 0.25f);
  EXPECT_FLOAT_EQ(t.velocity()[1], 0.0f);
  EXPECT_FLOAT_EQ(t.velocity()[2], 0.5f);
  EXPECT_NEAR(t.yaw(), kPi / 2 - 0.3, 1e-6);
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(std::isnan(t.acceleration()[i])) << "acceleration must be unset (NaN)";
    EXPECT_TRUE(std::isnan(t.jerk()[i]));
  }
  EXPECT_TRUE(std::isnan(t.yawspeed()));
  EXPECT_GT(t.timestamp(), 1'600'000'000'000'000ULL) << "timestamps are system-clock µs";
  ASSERT_GE(rx.heartbeats.size(), 5u) << wait_output(*bridge);
  for (const auto& [when, hb] : rx.heartbeats) {
    EXPECT_TRUE(hb.position());
    EXPECT_FALSE(hb.velocity() || hb.acceleration() || hb.attitude() || hb.body_rate() || hb.thrust_and_torque() ||
                 hb.direct_actuator());
  }
  const double span_s = std::chrono::duration<double>(rx.heartbeats.back().first - rx.heartbeats.front().first).count();
  const double rate_hz = static_cast<double>(rx.heartbeats.size() - 1) / span_s;
  EXPECT_GE(rate_hz, 10.0) << rx.heartbeats.size() << " heartbeats in " << span_s << " s";
  std::printf("heartbeat: %zu in %.3f s = %.1f Hz\n", rx.heartbeats.size(), span_s, rate_hz);

  // When the setpoints stop, then the heartbeat stops within the timeout (plus one heartbeat period
  // and delivery on a loaded machine) and the drone state says SAFE.
  rx = {};
  const auto watch_end = stopped + 1200ms;
  while (Clock::now() < watch_end) {
    std::this_thread::sleep_for(10ms);
    px4.drain(rx);
  }
  if (!rx.heartbeats.empty()) {
    const double last_s = std::chrono::duration<double>(rx.heartbeats.back().first - stopped).count();
    EXPECT_LT(last_s, kTimeoutS + 0.25) << "heartbeat went on " << last_s << " s after the last setpoint";
    std::printf("last heartbeat %.3f s after the last setpoint (timeout %.3f s)\n", last_s, kTimeoutS);
  }
  for (const auto& [when, tr] : rx.trajectory) {
    EXPECT_LT(std::chrono::duration<double>(when - stopped).count(), kTimeoutS + 0.25) << "setpoint after stale";
  }
  log.drain();
  EXPECT_EQ(log.states.back().twin_mode(), msg::TWIN_MODE_SAFE);

  // PX4 would return to OFFBOARD by itself once the heartbeat is back: the bridge keeps it stopped,
  // even with fresh setpoints, until the pilot takes over (PX4's intention leaves OFFBOARD).
  rx = {};
  send_for(500ms);
  EXPECT_TRUE(rx.heartbeats.empty()) << rx.heartbeats.size() << " heartbeats while waiting for the pilot";
  px4.set_status(true, 2);  // the pilot switches to Position mode: the idle hold heartbeat resumes
  ASSERT_TRUE(test::eventually(
      [&] {
        px4.drain(rx);
        return rx.heartbeats.size() >= 3;
      },
      10s))
      << wait_output(*bridge);
  px4.stop();
  ASSERT_FALSE(bridge->poll().has_value()) << "the bridge died";
  const std::string out = wait_output(*bridge);
  EXPECT_NE(out.find("p_des_W[0] is"), std::string::npos) << out;
  EXPECT_NE(out.find("offboard heartbeat started (position control, idle)"), std::string::npos) << out;
  EXPECT_NE(out.find("OFFBOARD engaged"), std::string::npos) << out;
  EXPECT_NE(out.find("offboard heartbeat stopped: newest position setpoint is"), std::string::npos) << out;
  EXPECT_NE(out.find("offboard heartbeat resumed (position control, idle)"), std::string::npos) << out;
  EXPECT_NE(out.find("waiting for the pilot to take over"), std::string::npos) << out;
}

}  // namespace
}  // namespace perch::twin
