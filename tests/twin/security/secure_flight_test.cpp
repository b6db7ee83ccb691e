// perch's flights with DDS Security on (issue 17), through the `perch` executable as a user runs
// them: `perch security init/check`, the lockstep demo over DDS, a launch file naming its
// security directory, and a real-time flight of px4-sim + px4-bridge + policy. Each on this test
// run's random domain, loopback only.
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "tests/temp_path.h"
#include "tests/twin/app/run_command.h"
#include "tests/twin/participants/participant_test_support.h"
#include "twin/security/security_store.h"

namespace perch::twin {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

class SecureFlight : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ::unsetenv(security::kSecurityEnv);
    fs::remove_all(dir());
    std::string out;
    ASSERT_EQ(testing::run_command(test::perch_binary() + " security init " + dir().string(), out), 0) << out;
  }
  static void TearDownTestSuite() { fs::remove_all(dir()); }
  static fs::path dir() { return perch::test::temp_path("secure_flight_keys"); }
};

TEST_F(SecureFlight, CheckVerifiesEveryRoleRenewReissuesOneAndATamperedFileIsNamed) {
  std::string out;
  ASSERT_EQ(testing::run_command(test::perch_binary() + " security check " + dir().string(), out), 0) << out;
  EXPECT_NE(out.find("role bridge: CN=perch bridge,O=perch"), std::string::npos) << out;
  EXPECT_NE(out.find("rt/*/perch/landing_goal, rt/*fmu/in/*\n"), std::string::npos) << out;  // the bridge may publish
  const fs::path copy = perch::test::temp_path("secure_flight_tampered");
  fs::remove_all(copy);
  fs::copy(dir(), copy, fs::copy_options::recursive);
  ASSERT_EQ(testing::run_command(test::perch_binary() + " security renew " + copy.string() + " policy --days 2", out),
            0)
      << out;
  EXPECT_NE(out.find("role policy: CN=perch policy,O=perch, certificate valid to"), std::string::npos) << out;
  const fs::path permissions = security::role_files(copy, "control").permissions;
  std::stringstream doc;
  doc << std::ifstream(permissions).rdbuf();
  std::string text = doc.str();
  text.replace(text.find("rotor_command"), 13, "twin_controlX");
  std::ofstream(permissions, std::ios::trunc) << text;
  EXPECT_NE(testing::run_command(test::perch_binary() + " security check " + copy.string(), out), 0) << out;
  EXPECT_NE(out.find("role control: FAILED"), std::string::npos) << out;
  EXPECT_NE(out.find(permissions.string()), std::string::npos) << out;
  fs::remove_all(copy);
}

// The README's demo over DDS (twin, control and policy as three processes, lockstep), secure.
TEST_F(SecureFlight, TheLockstepDemoLandsWithSecurity) {
  const fs::path out_dir = perch::test::temp_path("secure_demo");
  std::string out;
  const int rc = testing::run_command(test::perch_binary() + " demo --security " + dir().string() + " --domain " +
                                          std::to_string(test::test_domain_id()) + " --out " + out_dir.string(),
                                      out);
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("landing judge: landed"), std::string::npos) << out;
  fs::remove_all(out_dir);
}

TEST_F(SecureFlight, ALaunchFileNamesItsSecurityDirectory) {
  const fs::path file = dir().parent_path() / (dir().filename().string() + "_launch.toml");
  std::ofstream(file) << "domain = " << test::test_domain_id() << "\nsecurity = \"" << dir().filename().string()
                      << "\"\n[[set]]\nns = \"ls\"\nepisodes = 1\ntwin_args = [\"--time-limit\", \"0.2\"]\n";
  ChildProcess launch({test::perch_binary(), "launch", "--config", file.string()});
  const auto rc = launch.wait_for(60s);
  const std::string log = launch.drain_output();
  ASSERT_TRUE(rc.has_value()) << log;
  EXPECT_EQ(*rc, 0) << log;
  EXPECT_NE(log.find("DDS Security for every process, from " + fs::absolute(dir()).string()), std::string::npos) << log;
  EXPECT_NE(log.find("episode 1 finished after 100 steps"), std::string::npos) << log;
  std::ofstream(file, std::ios::trunc) << "security = \"no_such_keys\"\n[[set]]\nns = \"ls\"\n";
  std::string out;
  EXPECT_NE(testing::run_command(test::perch_binary() + " launch --config " + file.string(), out), 0);
  EXPECT_NE(out.find("security directory"), std::string::npos) << out;
  fs::remove(file);
}

// Two real-time flights at π/8 over PX4's interface: px4-sim with `sim_security` args, the bridge
// with --security and `bridge_args`, the policy with --security. Returns the logs; `landed` says
// whether px4-sim's judge called a flight landed. Real time over DDS is not deterministic (and CI
// runs other tests beside it): one landing of two is required, as in px4_sim_test.
std::string fly(const std::vector<std::string>& sim_security, const std::vector<std::string>& bridge_args,
                const std::string& keys, bool& landed) {
  const fs::path results = perch::test::temp_path("secure_px4_flight.jsonl");
  fs::remove(results);
  std::vector<std::string> sim_args{
      "px4-sim", "--plate-angle",         "0.3927",    "--flights",     "2", "--seed", "3", "--engage-after", "0.5,1",
      "--param", "MPC_TILTMAX_AIR=68.75", "--results", results.string()};
  sim_args.insert(sim_args.end(), sim_security.begin(), sim_security.end());
  std::vector<std::string> bridge{"px4-bridge",   "--security",    keys,    "--ns", "spx",
                                  "--scene-goal", "--plate-angle", "0.3927"};
  bridge.insert(bridge.end(), bridge_args.begin(), bridge_args.end());
  auto sim = test::start_perch(sim_args);
  auto bridge_process = test::start_perch(bridge);
  auto policy =
      test::start_perch({"policy", "--security", keys, "--ns", "spx", "--clock", "realtime", "--weights",
                         std::string(PERCH_SOURCE_DIR) + "/policy/models/landing_px4_residual_mlp_seed12.pnw"});
  std::string sim_out, bridge_out, policy_out;
  std::optional<int> code;
  for (const auto end = std::chrono::steady_clock::now() + 120s; !code && std::chrono::steady_clock::now() < end;) {
    (void)sim->read_output(sim_out);
    (void)bridge_process->read_output(bridge_out);
    (void)policy->read_output(policy_out);
    code = sim->poll();
    std::this_thread::sleep_for(50ms);
  }
  std::stringstream flights;
  flights << std::ifstream(results).rdbuf();
  fs::remove(results);
  landed = code == std::optional<int>(0) && flights.str().find("\"outcome\": \"landed\"") != std::string::npos &&
           bridge_out.find("episode 1 started (heading aligned)") != std::string::npos;
  return "px4-sim exit " + (code ? std::to_string(*code) : std::string("none (timeout)")) +
         ", flights: " + flights.str() + "\n--- px4-sim\n" + sim_out + "--- bridge\n" + bridge_out + "--- policy\n" +
         policy_out;
}

// Every participant secure (px4-sim standing in for PX4's agent with the px4-sim role).
TEST_F(SecureFlight, ThePolicyLandsThroughTheBridgeWithSecurity) {
  bool landed = false;
  const std::string logs = fly({"--security", dir().string()}, {}, dir().string(), landed);
  EXPECT_TRUE(landed) << logs;
}

// A uXRCE-DDS agent outside the secure domain (px4-sim without security): the bridge's PX4 side
// runs without security on a participant of its own, perch's side (the policy) stays secure.
TEST_F(SecureFlight, ASecureBridgeFliesAnAgentWithoutSecurity) {
  bool landed = false;
  const std::string logs = fly({}, {"--px4-no-security"}, dir().string(), landed);
  EXPECT_TRUE(landed) << logs;
}

}  // namespace
}  // namespace perch::twin
