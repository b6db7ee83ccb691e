// The control participant across processes, the cases the kill campaign found
// (tests/bench/kill_campaign.py, docs/reliability.md): in real time a policy that dies mid-flight
// leaves the drone held where it was, not flown on its last setpoint; and a twin started again
// beside a running control and policy (episode ids from 1 again) is flown by them.
#include <csignal>
#include <cstdlib>
#include <regex>
#include <thread>

#include <gtest/gtest.h>

#include "tests/twin/participants/participant_test_support.h"
#include "twin/dds/dds_participant.h"

namespace perch::twin {
namespace {

using namespace std::chrono_literals;

const std::string kWeights = std::string(PERCH_SOURCE_DIR) + "/policy/models/landing_mlp_seed1.pnw";

std::unique_ptr<ChildProcess> twin(const std::string& clock, const std::string& seed) {
  return test::start_perch({"twin", "--ns", "cpt", "--clock", clock, "--episodes", "1", "--seed", seed,
                            "--expect-readers", "2", "--task-of-weights", kWeights, "--plate-angle", "0.3927"});
}

// Reads `p`'s output into `out` until `pattern` shows or `timeout` passes.
bool wait_for(ChildProcess& p, std::string& out, const std::string& pattern, std::chrono::seconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    (void)p.read_output(out);
    if (out.find(pattern) != std::string::npos) return true;
    std::this_thread::sleep_for(20ms);
  }
  return false;
}

const std::vector<std::string> kRealtimeControl{
    "control", "--ns", "cpt", "--clock", "realtime", "--setpoint", "policy", "--task-of-weights", kWeights};

// A real-time set (control, policy, twin at π/8) whose control flies the policy's setpoints: the
// start of every real-time case below. A peer is hit, so UDP only (kUdpOnlyProfile).
struct RealtimeSet {
  explicit RealtimeSet(const std::string& seed) {
    EXPECT_EQ(setenv("PERCH_DDS_PROFILE", kUdpOnlyProfile, 1), 0);
    control = test::start_perch(kRealtimeControl);
    policy = test::start_perch({"policy", "--ns", "cpt", "--clock", "realtime", "--weights", kWeights});
    t = twin("realtime", seed);
  }
  ~RealtimeSet() { unsetenv("PERCH_DDS_PROFILE"); }
  // Until control flies the policy's setpoints (under ASan the first can come later than a second in).
  bool flying() {
    return wait_for(*t, twin_out, "episode 1 started", 30s) &&
           wait_for(*control, control_out, "flying the policy's setpoints", 30s);
  }
  std::unique_ptr<ChildProcess> control, policy, t;
  std::string twin_out, control_out;
};

// The episode's end in the twin's log: not out of bounds, no touchdown faster than the judge's 1 m/s.
void expect_safe_end(const std::string& twin_out) {
  std::smatch m;
  ASSERT_TRUE(std::regex_search(twin_out, m,
                                std::regex(R"(finished after \d+ steps \([\d.]+ s\): (\w+).*touchdown ([-\d.]+) m/s)")))
      << twin_out;
  EXPECT_NE(m[1].str(), "out_of_bounds") << twin_out;
  EXPECT_LE(std::stod(m[2].str()), 1.0) << "outcome " << m[1].str() << "\n" << twin_out;
}

// Given a real-time benchmark flight at π/8, when the policy is killed one second after the control
// flies its first setpoint, then the control participant holds the position reached (after
// --setpoint-timeout) for the rest of the episode, and the drone does not fly the dead policy's last
// setpoint into the plate: no touchdown faster than the judge's 1 m/s. (Whether the twin's watchdog also trips once is
// load-dependent — a control answer late by 100 ms on a busy CI machine — and not asserted.)
TEST(ControlParticipant, RealTimeHoldsThePositionWhenThePolicyDies) {
  RealtimeSet set("900001");
  // Killed once it flies: a policy that never spoke leaves the start hold, a case of its own.
  ASSERT_TRUE(set.flying()) << set.twin_out << set.control_out;
  std::this_thread::sleep_for(1s);
  set.policy->kill_now();
  ASSERT_TRUE(wait_for(*set.t, set.twin_out, "episode 1 finished", 30s)) << set.twin_out;
  EXPECT_TRUE(wait_for(*set.control, set.control_out, "for the rest of the episode", 2s)) << set.control_out;
  EXPECT_NE(set.control_out.find("holding position"), std::string::npos) << set.control_out;
  expect_safe_end(set.twin_out);
}

// Given the same flight, when the control participant is stopped for 0.4 s (the twin's watchdog
// trips its safe state after 0.1 s) and continued, then control does not hand the drone back to
// the policy (whose setpoints now act from wherever the safe descent left it: in the kill
// campaign that flew it out of bounds) but holds where it is for the rest of the episode.
TEST(ControlParticipant, RealTimeHoldsAfterTheTwinsSafeState) {
  RealtimeSet set("900002");
  ASSERT_TRUE(set.flying()) << set.twin_out << set.control_out;
  std::this_thread::sleep_for(500ms);
  ASSERT_EQ(::kill(set.control->pid(), SIGSTOP), 0);
  std::this_thread::sleep_for(400ms);
  ASSERT_EQ(::kill(set.control->pid(), SIGCONT), 0);
  ASSERT_TRUE(wait_for(*set.t, set.twin_out, "episode 1 finished", 30s)) << set.twin_out;
  EXPECT_NE(set.twin_out.find("safe state"), std::string::npos) << set.twin_out;
  EXPECT_TRUE(wait_for(*set.control, set.control_out, "for the rest of the episode", 2s)) << set.control_out;
  EXPECT_NE(set.control_out.find("the twin entered its safe state"), std::string::npos) << set.control_out;
  expect_safe_end(set.twin_out);
}

// Given the same flight, when the control participant is killed mid-flight (the twin's watchdog
// trips its safe state) and a new one is started, then the new one is picked up by the twin but
// does not fly the policy's setpoints from wherever the descent left the drone: it holds.
TEST(ControlParticipant, RealTimeARestartedControlJoiningMidFlightHolds) {
  RealtimeSet set("900003");
  ASSERT_TRUE(set.flying()) << set.twin_out << set.control_out;
  std::this_thread::sleep_for(500ms);
  set.control->kill_now();
  ASSERT_TRUE(wait_for(*set.t, set.twin_out, "safe state", 5s)) << set.twin_out;
  auto restarted = test::start_perch(kRealtimeControl);
  std::string restarted_out;
  ASSERT_TRUE(wait_for(*set.t, set.twin_out, "episode 1 finished", 40s)) << set.twin_out;
  EXPECT_TRUE(wait_for(*restarted, restarted_out, ", mid-flight", 2s)) << restarted_out;
  EXPECT_NE(restarted_out.find("for the rest of the episode"), std::string::npos) << restarted_out;
  expect_safe_end(set.twin_out);
}

// Given a lockstep control and policy that flew a twin's episode 1 to its end, when a twin is
// started again (the same seed: its episode 1 from step 0), then they fly it too and it lands as
// the first did. Before, the new state 0 was taken for the first twin's handshake repeat and never
// answered: the twin aborted after its lockstep timeout.
TEST(ControlParticipant, ARestartedTwinIsFlownByTheSameControlAndPolicy) {
  auto control = test::start_perch({"control", "--ns", "cpt", "--setpoint", "policy", "--task-of-weights", kWeights});
  auto policy = test::start_perch({"policy", "--ns", "cpt", "--weights", kWeights});
  std::string first, second;
  for (std::string* out : {&first, &second}) {
    auto t = twin("lockstep", "900002");
    const auto rc = t->wait_for(60s);
    *out = t->drain_output();
    ASSERT_EQ(rc, std::optional<int>(0)) << *out;
  }
  std::smatch a, b;
  const std::regex done(R"(episode 1 finished after (\d+) steps \([\d.]+ s\): (\w+))");
  ASSERT_TRUE(std::regex_search(first, a, done)) << first;
  ASSERT_TRUE(std::regex_search(second, b, done)) << second;
  EXPECT_EQ(a[1].str(), b[1].str()) << "the same seed flew a different episode";
  EXPECT_EQ(a[2].str(), b[2].str());
  EXPECT_GT(std::stoi(b[1].str()), 0) << second;
}

}  // namespace
}  // namespace perch::twin
