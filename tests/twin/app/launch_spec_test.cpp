// The `perch launch` file (twin/app/launch_spec.h): what it reads, and bad entries refused with
// the file and the entry named. The integer and string checks came of tests/fuzz/fuzz_launch_file's
// sibling finding in the training config (a float for an integer: undefined behaviour in toml++'s
// conversion; a wrong type silently took the default).
#include "twin/app/launch_spec.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "tests/temp_path.h"

namespace perch::twin {
namespace {

namespace fs = std::filesystem;

class LaunchSpecTest : public ::testing::Test {
 protected:
  void TearDown() override { fs::remove(file_); }
  LaunchSpec load(const std::string& text) {
    std::ofstream(file_, std::ios::trunc) << text;
    return load_launch_file(file_);
  }
  std::string error_of(const std::string& text) {
    try {
      validate(load(text));
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  }
  fs::path file_ = perch::test::temp_path("launch_spec_test.toml");
};

TEST_F(LaunchSpecTest, ReadsEverySetAndItsDefaults) {
  const LaunchSpec spec = load(
      "domain = 17\n[[set]]\nns = \"a\"\nepisodes = 3\nseed = 9\nclock = \"realtime\"\ntwin_args = [\"--x\"]\n"
      "[[set]]\n");
  EXPECT_EQ(spec.domain_id, 17);
  ASSERT_EQ(spec.sets.size(), 2u);
  EXPECT_EQ(spec.sets[0].ns, "a");
  EXPECT_EQ(spec.sets[0].episodes, 3);
  EXPECT_EQ(spec.sets[0].seed, 9u);
  EXPECT_EQ(spec.sets[0].clock, "realtime");
  EXPECT_EQ(spec.sets[0].twin_args, std::vector<std::string>{"--x"});
  EXPECT_EQ(spec.sets[1].ns, "twin1");
  EXPECT_EQ(spec.sets[1].seed, 1001u);
  EXPECT_EQ(spec.sets[1].clock, "lockstep");
}

TEST_F(LaunchSpecTest, BadEntriesAreRefusedNamingThem) {
  EXPECT_NE(error_of("[[set]]\nepisodes = 1e22\n").find("set 0.episodes must be an integer"), std::string::npos);
  EXPECT_NE(error_of("[[set]]\nepisodes = \"two\"\n").find("set 0.episodes must be an integer"), std::string::npos);
  EXPECT_NE(error_of("[[set]]\nepisodes = 0\n").find("set 0.episodes must be in [1, 1000000], got 0"),
            std::string::npos);
  EXPECT_NE(error_of("domain = 4294967297\n[[set]]\n").find("domain must be in [0, 232]"), std::string::npos);
  EXPECT_NE(error_of("[[set]]\nseed = -1\n").find("set 0.seed must be in [0, "), std::string::npos);
  EXPECT_NE(error_of("[[set]]\nns = 5\n").find("set 0.ns must be a string"), std::string::npos);
  EXPECT_NE(error_of("security = \"no_such_dir\"\n[[set]]\n").find("security directory"), std::string::npos);
  EXPECT_NE(error_of("[[set]]\nns = \"a\"\n[[set]]\nns = \"a\"\n").find("namespace 'a' used by two sets"),
            std::string::npos);
  EXPECT_NE(error_of("domain = 1\n").find("no [[set]]"), std::string::npos);
  EXPECT_NE(error_of("[[set]]\nclock = \"fast\"\n").find("clock must be lockstep or realtime"), std::string::npos);
  EXPECT_NE(error_of("[[set]\n").find(file_.string()), std::string::npos) << "a TOML syntax error names the file";
}

// A cluster in one file: [discovery], [trainer] and a host per part; for_host picks a host's part.
TEST_F(LaunchSpecTest, AClusterFileGivesEachHostItsPart) {
  const LaunchSpec spec = load(
      "[discovery]\nmode = \"server\"\nservers = [\"10.0.0.1\", \"10.0.0.2:11812\"]\nserver_hosts = [\"g\", \"r\"]\n"
      "[trainer]\nhost = \"g\"\nconfig = \"" +
      std::string(PERCH_SOURCE_DIR) +
      "/training/configs/default.toml\"\nargs = [\"--out\", \"x\"]\n"
      "[[set]]\nns = \"a\"\nhost = \"r\"\n[[set]]\nns = \"b\"\nhost = \"s\"\n");
  EXPECT_NO_THROW(validate(spec));
  EXPECT_EQ(spec.discovery.mode, "server");
  ASSERT_TRUE(spec.trainer.has_value());
  EXPECT_EQ(spec.trainer->args, (std::vector<std::string>{"--out", "x"}));
  const LaunchSpec g = for_host(spec, "g"), r = for_host(spec, "r"), s = for_host(spec, "s");
  EXPECT_TRUE(g.trainer.has_value());
  EXPECT_TRUE(g.sets.empty());
  EXPECT_FALSE(r.trainer.has_value());
  ASSERT_EQ(r.sets.size(), 1u);
  EXPECT_EQ(r.sets[0].ns, "a");
  ASSERT_EQ(s.sets.size(), 1u);
  EXPECT_EQ(s.sets[0].ns, "b");
  try {
    (void)for_host(spec, "nope");
    ADD_FAILURE() << "an unknown host was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no part of the launch file is for host 'nope' (hosts: g, r, s)"),
              std::string::npos)
        << e.what();
  }
}

TEST_F(LaunchSpecTest, ClusterMistakesAreRefusedNamingThem) {
  const std::string servers = "[discovery]\nmode = \"server\"\nservers = [\"10.0.0.1\"]\n";
  EXPECT_NE(error_of("[discovery]\nmode = \"radio\"\n[[set]]\n").find("mode must be loopback, multicast or server"),
            std::string::npos);
  EXPECT_NE(error_of("[discovery]\nmode = \"server\"\nservers = [\"10.0.0.300\"]\n[[set]]\n")
                .find("entry 0 '10.0.0.300' is not an IPv4 address"),
            std::string::npos);
  EXPECT_NE(error_of("[discovery]\nmode = \"multicast\"\nservers = [\"10.0.0.1\"]\n[[set]]\n")
                .find("servers are for mode server"),
            std::string::npos);
  EXPECT_NE(error_of("[[set]]\nhost = \"a\"\n[[set]]\n").find("1 of 2 parts"), std::string::npos);
  EXPECT_NE(error_of("[[set]]\nhost = \"a\"\n").find("need [discovery] mode = \"multicast\" or \"server\""),
            std::string::npos);
  // Hosts named, but not the servers': every host would run every server.
  EXPECT_NE(error_of(servers + "[[set]]\nhost = \"a\"\n").find("need [discovery] server_hosts"), std::string::npos);
  EXPECT_NE(error_of(servers + "server_hosts = [\"a\", \"b\"]\n[[set]]\nhost = \"a\"\n")
                .find("server_hosts names 2 hosts for 1 servers"),
            std::string::npos);
  fs::create_directories(file_.parent_path() / "launch_spec_keys");
  EXPECT_NE(error_of("security = \"launch_spec_keys\"\n" + servers + "[[set]]\n").find("with DDS Security"),
            std::string::npos);
  EXPECT_NE(error_of("[trainer]\n[[set]]\n").find("trainer.config is missing"), std::string::npos);
  EXPECT_NE(error_of("[trainer]\nconfig = \"nowhere.toml\"\n[[set]]\n").find("trainer config 'nowhere.toml' does not"),
            std::string::npos);
  // A host checks only its own parts' files: another host's policy need not exist here.
  const LaunchSpec other =
      load("[discovery]\nmode = \"multicast\"\n[[set]]\nhost = \"a\"\npolicy = \"elsewhere.pnw\"\n");
  EXPECT_NO_THROW(validate(other, /*check_files=*/false));
  EXPECT_THROW(validate(other), std::invalid_argument);
}

}  // namespace
}  // namespace perch::twin
