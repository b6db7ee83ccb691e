// Smoke test through the CLI (style.md §8): `perch train` with a tiny budget, then `perch eval` on
// its final weights, then `perch train --resume` on the same run.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/twin/app/run_command.h"

namespace {

namespace fs = std::filesystem;

using perch::testing::run_command;

TEST(TrainEvalCliTest, TrainThenEvalThenResume) {
  const std::string perch = std::string(PERCH_BINARY_DIR) + "/perch";
  const fs::path dir = fs::temp_directory_path() / ("perch_train_smoke_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path config = dir / "tiny.toml";
  std::ofstream(config) << "seed = 5\n[task]\nepisode_time_s = 2.0\n[demos]\nepisodes = 4\n"
                           "[schedule]\nupdates = 40\nwarmup_env_steps = 200\neval_every_updates = 20\n"
                           "eval_episodes = 2\ncheckpoint_every_updates = 20\n[td3]\naverage_actor_last = 0.5\n";
  const fs::path out = dir / "run";
  std::string text;
  ASSERT_EQ(run_command(perch + " train --config " + config.string() + " --out " + out.string(), text), 0) << text;
  EXPECT_NE(text.find("updates      40/40"), std::string::npos) << text;
  for (const char* f :
       {"config.toml", "seed", "git_revision", "metrics.csv", "checkpoints/latest", "final/actor.pnw"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  // The actor's average over updates 21–40: an actor step every second update, 10 in all.
  EXPECT_TRUE(fs::exists(out / "final/actor_average.pnw"));
  EXPECT_EQ(nlohmann::json::parse(std::ifstream(out / "final/state.json")).at("actor_average_steps").get<int>(), 10);
  std::ifstream metrics(out / "metrics.csv");
  std::string header, row1, row2;
  std::getline(metrics, header);
  std::getline(metrics, row1);
  std::getline(metrics, row2);
  EXPECT_EQ(header.rfind("q_updates,", 0), 0u) << header;
  EXPECT_NE(header.find("success_0.392699"), std::string::npos) << header;
  EXPECT_EQ(row1.rfind("20,", 0), 0u) << row1;
  EXPECT_EQ(row2.rfind("40,", 0), 0u) << row2;

  ASSERT_EQ(run_command(perch + " eval --weights " + (out / "final/actor.pnw").string() +
                            " --episodes 2 --angles 0,0.7853981634 --json",
                        text),
            0)
      << text;
  const nlohmann::json j = nlohmann::json::parse(text);
  ASSERT_EQ(j.at("angles").size(), 2u);
  for (const auto& a : j.at("angles")) {
    EXPECT_EQ(a.at("episodes").get<int>(), 2);
    for (const char* k : {"angle_rad", "goal_reached_rate", "landed_rate", "touchdown_speed_mps", "tilt_error_rad"}) {
      EXPECT_TRUE(a.contains(k)) << k;
    }
  }
  EXPECT_NEAR(j["angles"][1]["angle_rad"].get<double>(), 0.7853981634, 1e-9);

  // --episodes-csv: one row per episode, seeds in order, μ's columns last.
  const fs::path csv = dir / "episodes.csv";
  ASSERT_EQ(run_command(perch + " eval --weights " + (out / "final/actor.pnw").string() +
                            " --episodes 2 --angles 0,0.7853981634 --randomize --episodes-csv " + csv.string(),
                        text),
            0)
      << text;
  std::ifstream csv_file(csv);
  std::vector<std::string> lines;
  for (std::string line; std::getline(csv_file, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 5u);
  EXPECT_EQ(lines[0].rfind("angle_rad,seed,goal_reached,outcome,", 0), 0u) << lines[0];
  EXPECT_NE(lines[0].find(",mass_scale,"), std::string::npos) << lines[0];
  EXPECT_EQ(lines[0].substr(lines[0].size() - 15), ",friction_scale") << lines[0];
  EXPECT_NE(lines[2].find(",20260102,"), std::string::npos) << lines[2];
  EXPECT_NE(lines[3].find(",20261101,"), std::string::npos) << lines[3];  // angle 1, episode 0

  // perch select: the run's candidates on validation episodes, the best copied to best/.
  ASSERT_EQ(run_command(perch + " select --run " + out.string() + " --episodes 1 --angles 0,0.3927", text), 0) << text;
  EXPECT_NE(text.find("u20/actor_target"), std::string::npos) << text;
  EXPECT_NE(text.find("<- best"), std::string::npos) << text;
  ASSERT_TRUE(fs::exists(out / "best/actor.pnw"));
  std::ifstream selection_file(out / "best/selection.json");
  const nlohmann::json selection = nlohmann::json::parse(selection_file);
  // u20, u40: actor and target each, and u40's actor average (updates 21–40)
  EXPECT_EQ(selection.at("candidates").size(), 5u) << selection.dump();
  EXPECT_EQ(selection.at("seed").get<long long>(), 90000000);
  ASSERT_EQ(
      run_command(perch + " eval --weights " + (out / "best/actor.pnw").string() + " --episodes 1 --angles 0", text),
      0)
      << text;  // its config is found (the run's config.toml, above best/)
  EXPECT_NE(run_command(perch + " select --run " + out.string() + " --seed 20260101 --episodes 1", text), 0);
  EXPECT_NE(text.find("for reporting only"), std::string::npos) << text;

  ASSERT_EQ(run_command(perch + " train --resume " + out.string() + " --updates 60", text), 0) << text;
  EXPECT_NE(text.find("resumed"), std::string::npos) << text;
  EXPECT_NE(text.find("after 60 updates"), std::string::npos) << text;
  // The resumed run goes on with the average it had (10 steps) for its 10 more actor steps.
  EXPECT_EQ(nlohmann::json::parse(std::ifstream(out / "final/state.json")).at("actor_average_steps").get<int>(), 20);

  // Bad input names the value.
  EXPECT_NE(run_command(perch + " eval --weights " + (out / "final/actor.pnw").string() + " --angles 0,abc", text), 0);
  EXPECT_NE(text.find("abc"), std::string::npos) << text;
  fs::remove_all(dir);
}

// The thesis' recipe (training/configs/thesis.toml: hover demonstrator, every issue-13 fix on)
// runs end to end on a tiny budget (CleanRL's habit: every algorithm config gets a smoke run).
TEST(TrainEvalCliTest, ThesisRecipeTrainsOnATinyBudget) {
  const std::string perch = std::string(PERCH_BINARY_DIR) + "/perch";
  const fs::path dir = fs::temp_directory_path() / ("perch_thesis_smoke_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string config = std::string(PERCH_SOURCE_DIR) + "/training/configs/thesis.toml";
  std::string text;
  ASSERT_EQ(run_command(perch + " train --config " + config + " --updates 300 --out " + (dir / "run").string(), text),
            0)
      << text;
  EXPECT_NE(text.find("after 300 updates"), std::string::npos) << text;
  EXPECT_TRUE(fs::exists(dir / "run" / "final" / "actor.pnw"));
  // The resolved config records the recipe's switches.
  std::ifstream in(dir / "run" / "config.toml");
  const std::string resolved((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char* line :
       {"demonstrator = \"hover\"", "n_step = 5", "clean_labels = true", "reward_before_contact = true"})
    EXPECT_NE(resolved.find(line), std::string::npos) << line;
  fs::remove_all(dir);
}

// perch eval --demonstrator flies the default task's perching demonstrator: at π/8, nominal, it
// lands through the goal (docs/results.md: 100 of 100), and the closest-approach breakdown's
// largest part is the episode's min_goal_distance_ratio.
TEST(TrainEvalCliTest, EvalDemonstratorLandsAtPiOver8) {
  const std::string perch = std::string(PERCH_BINARY_DIR) + "/perch";
  std::string text;
  ASSERT_EQ(run_command(perch + " eval --demonstrator --episodes 1 --angles 0.3926990817 --json", text), 0) << text;
  const nlohmann::json a = nlohmann::json::parse(text).at("angles").at(0);
  EXPECT_EQ(a.at("success_rate").get<double>(), 1.0) << text;
  const nlohmann::json& c = a.at("closest_approach");
  double worst = 0.0;
  for (const char* part : {"position", "velocity", "z_axis", "angular_velocity"})
    worst = std::max(worst, c.at(part).get<double>());
  EXPECT_NEAR(worst, a.at("min_goal_distance_ratio").get<double>(), 1e-12) << text;
  EXPECT_LT(worst, 1.0) << text;
}

// --nominal evaluates a config that randomizes on nominal dynamics; --randomize and --nominal
// together are refused naming both.
TEST(TrainEvalCliTest, EvalNominalOverridesARandomizingConfig) {
  const std::string perch = std::string(PERCH_BINARY_DIR) + "/perch";
  const std::string config = std::string(PERCH_SOURCE_DIR) + "/training/configs/residual_randomized.toml";
  const std::string base = perch + " eval --demonstrator --task-config " + config + " --episodes 1 --angles 0.3927";
  std::string text;
  ASSERT_EQ(run_command(base, text), 0) << text;
  EXPECT_NE(text.find("dynamics randomized"), std::string::npos) << text;
  ASSERT_EQ(run_command(base + " --nominal", text), 0) << text;
  EXPECT_NE(text.find("dynamics nominal"), std::string::npos) << text;
  EXPECT_NE(run_command(base + " --nominal --randomize", text), 0);
  EXPECT_NE(text.find("--randomize excludes --nominal"), std::string::npos) << text;
}

}  // namespace
