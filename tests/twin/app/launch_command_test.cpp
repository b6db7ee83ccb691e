// Smoke test of `perch launch`: two tiny lockstep sets side by side under namespaces, logs
// prefixed per process, exit 0; and a failing process makes launch stop everything and exit
// with 10 + its index; a real-time set runs its whole domain on the UDP-only participant profile.
#include <cstdlib>
#include <fstream>

#include <gtest/gtest.h>

#include "tests/twin/participants/participant_test_support.h"

namespace perch::twin {
namespace {

using namespace std::chrono_literals;

TEST(LaunchCommand, TwoTinySetsFinishAndLogsArePrefixed) {
  auto launch = test::start_perch({"launch", "--ns", "la,lb", "--episodes", "1", "--twin-args=--time-limit 0.2"});
  const auto rc = launch->wait_for(60s);
  const std::string log = launch->drain_output();
  ASSERT_TRUE(rc.has_value()) << log;
  EXPECT_EQ(*rc, 0) << log;
  EXPECT_NE(log.find("[la/twin]"), std::string::npos) << log;
  EXPECT_NE(log.find("[lb/control]"), std::string::npos) << log;
  EXPECT_NE(log.find("episode 1 finished after 100 steps"), std::string::npos) << log;
  EXPECT_NE(log.find("every set finished"), std::string::npos) << log;
}

TEST(LaunchCommand, FailingProcessStopsAllAndExitCodeSaysWhich) {
  // The twin of set 0 (process #1 after its control) gets a bad airframe and fails at start.
  const std::string file = testing::TempDir() + "/perch_launch_test.toml";
  {
    std::ofstream out(file);
    out << "domain = " << test::test_domain_id() << "\n"
        << "[[set]]\nns = \"lf\"\nepisodes = 1\ntwin_args = [\"--airframe\", \"no_such_airframe\"]\n";
  }
  auto launch =
      std::make_unique<ChildProcess>(std::vector<std::string>{test::perch_binary(), "launch", "--config", file});
  const auto rc = launch->wait_for(60s);
  const std::string log = launch->drain_output();
  ASSERT_TRUE(rc.has_value()) << log;
  EXPECT_EQ(*rc, 11) << log;
  EXPECT_NE(log.find("process #1 lf/twin failed"), std::string::npos) << log;
}

TEST(LaunchCommand, RealTimeSetRunsTheUdpOnlyProfile) {
  ::unsetenv("PERCH_DDS_PROFILE");  // the children inherit this process's environment
  auto launch = test::start_perch(
      {"launch", "--ns", "lr", "--episodes", "1", "--clock", "realtime", "--twin-args=--time-limit 0.2"});
  const auto rc = launch->wait_for(60s);
  const std::string log = launch->drain_output();
  ASSERT_TRUE(rc.has_value()) << log;
  EXPECT_EQ(*rc, 0) << log;
  EXPECT_NE(log.find("DDS participant profile perch_participant_udp (UDP only) for every process"), std::string::npos)
      << log;
  EXPECT_NE(log.find("episode 1 finished"), std::string::npos) << log;
}

}  // namespace
}  // namespace perch::twin
