// `perch bench-rl`, `perch train` and `perch eval` on the RL reference suite through the CLI
// (CleanRL's habit: every algorithm gets a smoke run): TD3 on Pendulum and PPO on LunarLander on
// tiny budgets, two seeds at once, the evaluation table, summary.json and the learning curve;
// TD3 + HER + demonstrations on the goal-conditioned lander; bad input named.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/twin/app/run_command.h"

namespace {

namespace fs = std::filesystem;

using perch::testing::run_command;

class BenchRlCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("perch_bench_rl_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }
  const std::string perch_ = std::string(PERCH_BINARY_DIR) + "/perch";
  fs::path dir_;
};

TEST_F(BenchRlCliTest, Td3OnPendulumTwoSeedsGivesTheTableSummaryAndCurve) {
  const fs::path config = write("pendulum.toml",
                                "env = \"pendulum\"\n[her]\nstrategy = \"none\"\nk = 0\n[demos]\nepisodes = 0\n"
                                "[network]\nhidden = 32\nlayer_norm = false\n[td3]\nbatch = 64\nclip_targets = false\n"
                                "average_actor_last = 0.5\n"
                                "[exploration]\naction_noise = 0.1\nparameter_noise = false\nuniform_warmup = true\n"
                                "[schedule]\nupdates = 200\nenv_steps_per_update = 1.0\nwarmup_env_steps = 400\n"
                                "eval_every_updates = 100\neval_episodes = 2\nthreads = 1\n");
  std::string text;
  ASSERT_EQ(run_command(perch_ + " bench-rl --config " + config.string() + " --seeds 1-2 --jobs 2 --episodes 3 --out " +
                            (dir_ / "bench").string(),
                        text),
            0)
      << text;
  EXPECT_NE(text.find("mean ± std over 2 seeds"), std::string::npos) << text;
  const nlohmann::json s = nlohmann::json::parse(std::ifstream(dir_ / "bench" / "summary.json"));
  EXPECT_EQ(s.at("env"), "pendulum");
  // The runs kept the actor's average (td3.average_actor_last): its own table, the same episodes.
  EXPECT_NE(text.find("the average of the actor's weights"), std::string::npos) << text;
  for (int i = 0; i < 2; ++i) {
    const double r = s["seeds"][i].at("average_return_mean").get<double>();
    EXPECT_LT(r, 0.0);
    EXPECT_GT(r, -16.3 * 200);
  }
  EXPECT_NEAR(
      s.at("average_return_mean_over_seeds").get<double>(),
      (s["seeds"][0]["average_return_mean"].get<double>() + s["seeds"][1]["average_return_mean"].get<double>()) / 2,
      1e-9);
  EXPECT_EQ(s.at("algo"), "td3");
  ASSERT_EQ(s.at("seeds").size(), 2u);
  for (const auto& seed : s.at("seeds")) {
    const double r = seed.at("return_mean").get<double>();
    // Pendulum's return over 200 steps lies in [−16.27·200, 0].
    EXPECT_LT(r, 0.0);
    EXPECT_GT(r, -16.3 * 200);
  }
  // Progress evaluations at 100 and 200 updates, shared by both seeds.
  ASSERT_EQ(s.at("curve").size(), 2u);
  EXPECT_EQ(s["curve"][1].at("q_updates").get<double>(), 200.0);
  // `perch eval` on one of them: the same return as the table (same episodes and seeds).
  ASSERT_EQ(run_command(perch_ + " eval --weights " + (dir_ / "bench/seed1/final/actor.pnw").string() +
                            " --episodes 3 --seed 20260101 --threads 2 --json",
                        text),
            0)
      << text;
  const nlohmann::json e = nlohmann::json::parse(text);
  EXPECT_NEAR(e.at("return_mean").get<double>(), s["seeds"][0].at("return_mean").get<double>(), 1e-6);
  // --episodes-csv: a row per episode, whose returns average to the same mean.
  const fs::path csv = dir_ / "episodes.csv";
  ASSERT_EQ(run_command(perch_ + " eval --weights " + (dir_ / "bench/seed1/final/actor.pnw").string() +
                            " --episodes 3 --seed 20260101 --episodes-csv " + csv.string(),
                        text),
            0)
      << text;
  std::ifstream rows(csv);
  std::string line;
  std::getline(rows, line);
  EXPECT_EQ(line, "seed,return,length,end,last_reward,goal");
  double sum = 0.0;
  int count = 0;
  while (std::getline(rows, line)) {
    std::stringstream fields(line);
    std::string seed, ret, length, end;
    std::getline(fields, seed, ',');
    std::getline(fields, ret, ',');
    std::getline(fields, length, ',');
    std::getline(fields, end, ',');
    EXPECT_EQ(seed, std::to_string(20260101 + count));
    EXPECT_EQ(length, "200");  // Pendulum always runs to its time limit
    EXPECT_EQ(end, "truncated");
    sum += std::stod(ret);
    ++count;
  }
  EXPECT_EQ(count, 3);
  EXPECT_NEAR(sum / 3, e.at("return_mean").get<double>(), 1e-5);
  // The landing task's options are refused by name.
  EXPECT_NE(run_command(perch_ + " eval --weights " + (dir_ / "bench/seed1/final/actor.pnw").string() + " --angles 0.3",
                        text),
            0);
  EXPECT_NE(text.find("--angles"), std::string::npos) << text;
}

TEST_F(BenchRlCliTest, PpoOnLunarLanderRunsOnItsEnvStepBudget) {
  const fs::path config = write("lunar_ppo.toml",
                                "env = \"lunar\"\nalgo = \"ppo\"\n[network]\nhidden = 16\nlayer_norm = false\n"
                                "[schedule]\neval_episodes = 1\n[ppo]\nenvs = 2\nsteps_per_env = 256\n"
                                "minibatch = 64\nepochs = 2\nenv_steps = 100000\neval_every_env_steps = 512\n");
  std::string text;
  ASSERT_EQ(run_command(perch_ + " bench-rl --config " + config.string() +
                            " --seeds 3 --jobs 1 --episodes 2 --env-steps 1024" + " --out " + (dir_ / "bench").string(),
                        text),
            0)
      << text;
  const nlohmann::json s = nlohmann::json::parse(std::ifstream(dir_ / "bench" / "summary.json"));
  EXPECT_EQ(s.at("algo"), "ppo");
  EXPECT_TRUE(std::isfinite(s["seeds"][0].at("return_mean").get<double>()));
  ASSERT_EQ(s.at("curve").size(), 2u);  // at 512 and 1024 env steps
  EXPECT_EQ(s["curve"][1].at("env_steps").get<double>(), 1024.0);
  for (const char* f : {"final/actor.pnw", "final/value.pnw", "final/log_std.txt", "metrics.csv", "config.toml"}) {
    EXPECT_TRUE(fs::exists(dir_ / "bench" / "seed3" / f)) << f;
  }
}

TEST_F(BenchRlCliTest, GoalConditionedLunarLanderTrainsWithHerAndDemonstrations) {
  const fs::path config = write("lunar_goal.toml",
                                "env = \"lunar-goal\"\n[her]\nstrategy = \"episode\"\nk = 4\n[demos]\nepisodes = 2\n"
                                "[network]\nhidden = 32\n[exploration]\nparameter_noise = false\n"
                                "[schedule]\nupdates = 60\nwarmup_env_steps = 200\neval_every_updates = 30\n"
                                "eval_episodes = 2\nthreads = 1\n");
  std::string text;
  ASSERT_EQ(run_command(perch_ + " train --config " + config.string() + " --out " + (dir_ / "run").string(), text), 0)
      << text;
  EXPECT_NE(text.find("lunar-goal goal"), std::string::npos) << text;
  ASSERT_EQ(run_command(perch_ + " eval --weights " + (dir_ / "run/final/actor.pnw").string() + " --episodes 2", text),
            0)
      << text;
  EXPECT_NE(text.find("goal reached"), std::string::npos) << text;
}

TEST_F(BenchRlCliTest, BadInputIsNamed) {
  std::string text;
  EXPECT_NE(run_command(perch_ + " bench-rl --config " + std::string(PERCH_SOURCE_DIR) +
                            "/training/configs/default.toml --seeds 1",
                        text),
            0);
  EXPECT_NE(text.find("landing task is benchmarked by perch eval"), std::string::npos) << text;
  const fs::path config = write("pendulum.toml", "env = \"pendulum\"\n");
  EXPECT_NE(run_command(perch_ + " bench-rl --config " + config.string() + " --seeds 1,x", text), 0);
  EXPECT_NE(text.find("\"x\""), std::string::npos) << text;
  // PPO's budget flag on a TD3 config.
  EXPECT_NE(
      run_command(perch_ + " train --config " + config.string() + " --env-steps 100 --out " + (dir_ / "t").string(),
                  text),
      0);
  EXPECT_NE(text.find("--env-steps is PPO's budget"), std::string::npos) << text;
  const fs::path bad = write("bad.toml", "env = \"mars\"\n");
  EXPECT_NE(run_command(perch_ + " train --config " + bad.string() + " --out " + (dir_ / "r").string(), text), 0);
  EXPECT_NE(text.find("mars"), std::string::npos) << text;
}

}  // namespace
