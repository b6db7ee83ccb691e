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

}  // namespace
}  // namespace perch::twin
