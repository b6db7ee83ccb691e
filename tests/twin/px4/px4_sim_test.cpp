// `perch px4-sim` + `perch px4-bridge` + `perch policy` in real time over loopback DDS (random
// domain per run), as three child processes: the PX4-interface vehicle flies perch's twin with
// PX4's controller cascade and offboard rules; the simulated pilot engages OFFBOARD after a random
// delay with the vehicle at a random heading. This test process watches PX4's vehicle_status the
// way a ground station would (PX4's topics, PX4's QoS).
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "px4_msgs/VehicleStatusPubSubTypes.h"
#include "tests/temp_path.h"
#include "tests/twin/participants/participant_test_support.h"
#include "twin/dds/dds_endpoint.h"
#include "twin/px4/px4_bridge.h"
#include "twin/px4/px4_message_versions.h"

namespace perch::twin {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
namespace px4msg = px4_msgs::msg::dds_;

const std::string kWeights = std::string(PERCH_SOURCE_DIR) + "/policy/models/landing_px4_residual_mlp_seed12.pnw";

// The three processes of a flight; their output is read while they run (a full pipe would block them).
struct Chain {
  std::unique_ptr<ChildProcess> sim, bridge, policy;
  std::string sim_out, bridge_out, policy_out;
  void pump() {
    if (sim) (void)sim->read_output(sim_out);
    if (bridge) (void)bridge->read_output(bridge_out);
    if (policy) (void)policy->read_output(policy_out);
  }
  std::string logs() {
    pump();
    return "--- px4-sim\n" + sim_out + "--- px4-bridge\n" + bridge_out + "--- policy\n" + policy_out;
  }
  // Waits for px4-sim to finish its flights (reading everyone's output meanwhile).
  std::optional<int> wait_sim(std::chrono::seconds limit) {
    const auto end = Clock::now() + limit;
    while (Clock::now() < end) {
      pump();
      if (const auto code = sim->poll()) return code;
      std::this_thread::sleep_for(50ms);
    }
    return std::nullopt;
  }
};

std::vector<std::string> read_lines(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// Given px4-sim speaking PX4 v1.16's topics (vehicle_status_v1) and the bridge told the same, when
// two flights at π/8 are flown (random heading, OFFBOARD engaged 0.5–2 s after each start), then
// both start an episode after the heading is aligned, and the policy lands on the plate (the
// judge's verdict in px4-sim), committed by the bridge's forced disarm. Real time over DDS is not
// deterministic: one landing of the two is required (the rates are the benchmark's,
// tests/bench/px4_flight_bench.sh: 40 of 40 at π/8 and π/4, docs/px4.md), and the count is printed.
TEST(Px4Sim, ThePolicyLandsThroughTheBridge) {
  const std::filesystem::path results = perch::test::temp_path("px4_sim_flights.jsonl");
  std::filesystem::remove(results);
  Chain c;
  c.sim =
      test::start_perch({"px4-sim", "--px4-version", "1.16", "--plate-angle", "0.3927", "--flights", "2", "--seed", "7",
                         "--engage-after", "0.5,2", "--param", "MPC_TILTMAX_AIR=68.75", "--results", results.string()});
  c.bridge = test::start_perch(
      {"px4-bridge", "--px4-version", "1.16", "--ns", "px0", "--scene-goal", "--plate-angle", "0.3927"});
  c.policy = test::start_perch({"policy", "--ns", "px0", "--clock", "realtime", "--weights", kWeights});
  const std::optional<int> code = c.wait_sim(90s);
  ASSERT_TRUE(code.has_value()) << "px4-sim did not finish\n" << c.logs();
  EXPECT_EQ(*code, 0) << c.logs();
  const std::vector<std::string> flights = read_lines(results);
  ASSERT_EQ(flights.size(), 2u) << c.logs();
  int landed = 0;
  for (const std::string& f : flights) landed += f.find("\"outcome\": \"landed\"") != std::string::npos ? 1 : 0;
  std::printf("px4-sim: %d of 2 flights landed through the bridge\n", landed);
  EXPECT_GE(landed, 1) << c.logs();
  EXPECT_FALSE(c.bridge->poll().has_value()) << "the bridge ended\n" << c.logs();
  EXPECT_FALSE(c.policy->poll().has_value()) << "the policy ended\n" << c.logs();
  c.pump();
  EXPECT_NE(c.bridge_out.find("episode 1 started (heading aligned)"), std::string::npos) << c.logs();
  EXPECT_NE(c.bridge_out.find("episode 2 started (heading aligned)"), std::string::npos) << c.logs();
  EXPECT_NE(c.bridge_out.find("perch commit, forced disarm sent"), std::string::npos) << c.logs();
  EXPECT_NE(c.sim_out.find("disarmed in the air (forced)"), std::string::npos) << c.logs();
  std::filesystem::remove(results);
}

// Given a flight in OFFBOARD, when the policy process is killed (SIGKILL) mid-flight, then the
// bridge stops the heartbeat (the setpoint writer's liveliness, the setpoint timeout), px4-sim
// declares offboard lost after COM_OF_LOSS_T and falls back to Position mode (failsafe), where it
// hovers: the flight ends by its timeout in the air, not crashed, and nobody else died.
TEST(Px4Sim, KillingThePolicyMidFlightTriggersPx4sFailsafe) {
  DdsParticipant p({test::test_domain_id(), "test_px4_sim_ground_station"});
  DdsReader<px4msg::VehicleStatus_PubSubType> status(p, px4_topic("", "out", "vehicle_status"), "px4_reader");
  const std::filesystem::path results = perch::test::temp_path("px4_sim_failsafe.jsonl");
  std::filesystem::remove(results);
  Chain c;
  c.sim = test::start_perch({"px4-sim", "--plate-angle", "0.3927", "--flights", "1", "--heading", "2.5",
                             "--engage-after", "0.5,0.5", "--flight-timeout", "7", "--param", "MPC_TILTMAX_AIR=68.75",
                             "--results", results.string()});
  c.bridge = test::start_perch({"px4-bridge", "--ns", "px1", "--scene-goal", "--plate-angle", "0.3927"});
  c.policy = test::start_perch({"policy", "--ns", "px1", "--clock", "realtime", "--weights", kWeights});

  // Watch vehicle_status: OFFBOARD, then (after the kill) Position mode with failsafe set.
  std::optional<Clock::time_point> offboard_at, killed_at, failsafe_at;
  px4msg::VehicleStatus_ s;
  const auto end = Clock::now() + 60s;
  while (Clock::now() < end && !failsafe_at) {
    c.pump();
    while (status.take(s) == TakeResult::kSample) {
      if (!offboard_at && s.nav_state() == 14) offboard_at = Clock::now();
      if (killed_at && s.nav_state() == 2 && s.failsafe()) failsafe_at = Clock::now();
    }
    // Kill during the alignment turn (heading 2.5 rad: about 1.5 s of turning) or just after.
    if (offboard_at && !killed_at && Clock::now() - *offboard_at > 1.0s) {
      (void)c.policy->kill_now();
      killed_at = Clock::now();
    }
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_TRUE(offboard_at.has_value()) << c.logs();
  ASSERT_TRUE(killed_at.has_value()) << c.logs();
  ASSERT_TRUE(failsafe_at.has_value()) << "no failsafe after the kill\n" << c.logs();
  const double after_s = std::chrono::duration<double>(*failsafe_at - *killed_at).count();
  std::printf("failsafe (Position mode) %.2f s after the policy was killed\n", after_s);
  // Liveliness lease 0.5 s or setpoint timeout 0.5 s, heartbeat period 50 ms, COM_OF_LOSS_T 1 s.
  EXPECT_LT(after_s, 2.5) << c.logs();
  const std::optional<int> code = c.wait_sim(30s);
  ASSERT_TRUE(code.has_value()) << c.logs();
  EXPECT_EQ(*code, 0) << c.logs();
  const std::vector<std::string> flights = read_lines(results);
  ASSERT_EQ(flights.size(), 1u) << c.logs();
  EXPECT_NE(flights[0].find("\"outcome\": \"timeout\""), std::string::npos) << flights[0] << "\n" << c.logs();
  EXPECT_FALSE(c.bridge->poll().has_value()) << "the bridge died with the policy\n" << c.logs();
  c.pump();
  EXPECT_NE(c.bridge_out.find("offboard heartbeat stopped"), std::string::npos) << c.logs();
  std::filesystem::remove(results);
}

}  // namespace
}  // namespace perch::twin
