#include "training/return_evaluation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "tests/training/point_mass_env.h"

namespace perch::training {
namespace {

// Each step earns the start's feature; episodes last 4 steps. The start is drawn from the
// episode's own seed, so the returns are known: 4 · u_i.
class ConstantRewardEnv final : public GoalEnv {
 public:
  ConstantRewardEnv() {
    spec_.feature_dim = 1;
    spec_.goal_dim = 0;
    spec_.obs_dim = 1;
    spec_.action_dim = 1;
    spec_.goal_is_terminal = false;
    spec_.reward = [](const Eigen::Ref<const Eigen::VectorXd>&, const Eigen::Ref<const Eigen::VectorXd>&) {
      return 0.0;
    };
    spec_.observe = [](const Eigen::Ref<const Eigen::VectorXd>& f, const Eigen::Ref<const Eigen::VectorXd>&,
                       Eigen::Ref<Eigen::VectorXd> o) { o = f; };
  }
  const GoalTaskSpec& spec() const override { return spec_; }
  int max_steps() const override { return 4; }
  EpisodeStart sample_start(std::mt19937_64& rng, double) override {
    EpisodeStart s;
    s.goal = Eigen::VectorXd(0);
    s.features = Eigen::VectorXd::Constant(1, std::uniform_real_distribution<double>(0.0, 1.0)(rng));
    return s;
  }
  void reset(const EpisodeStart& s) override { value_ = s.features[0]; }
  StepStatus step(const Eigen::VectorXd&) override { return StepStatus::kRunning; }
  Eigen::VectorXd demonstrator_action() override { return Eigen::VectorXd::Zero(1); }
  Eigen::VectorXd features() const override { return Eigen::VectorXd::Constant(1, value_); }
  Eigen::VectorXd achieved_goal() const override { return Eigen::VectorXd(0); }
  bool has_step_reward() const override { return true; }
  double step_reward() const override { return value_; }

 private:
  GoalTaskSpec spec_;
  double value_ = 0.0;
};

TEST(ReturnEvaluation, MeanAndStdOfTheReturnsOfSeededEpisodes) {
  const auto make = [] { return std::make_unique<ConstantRewardEnv>(); };
  const int n = 7;
  std::vector<double> expected;
  for (int i = 0; i < n; ++i) {
    std::mt19937_64 rng(40 + i);
    expected.push_back(4.0 * std::uniform_real_distribution<double>(0.0, 1.0)(rng));
  }
  double mean = 0.0, var = 0.0;
  for (double r : expected) mean += r / n;
  for (double r : expected) var += (r - mean) * (r - mean) / n;
  const ReturnStats one = evaluate_returns(make, nullptr, n, 40, 1);
  EXPECT_EQ(one.episodes, n);
  EXPECT_NEAR(one.mean, mean, 1e-12);
  EXPECT_NEAR(one.std, std::sqrt(var), 1e-12);
  EXPECT_DOUBLE_EQ(one.mean_length, 4.0);
  EXPECT_EQ(one.goal_rate, 0.0);
  EXPECT_TRUE(one.own_reward);  // judged by its return
  // A sparse goal task has no reward of its own: it is judged by the goal rate.
  const ReturnStats sparse = evaluate_returns([] { return std::make_unique<testing::PointMassEnv>(); }, nullptr, 4, 40);
  EXPECT_FALSE(sparse.own_reward);
  EXPECT_EQ(sparse.mean, 0.0);
  // Two threads: the same episodes, the same numbers.
  const ReturnStats two = evaluate_returns(make, nullptr, n, 40, 2);
  EXPECT_NEAR(two.mean, one.mean, 1e-12);
  EXPECT_NEAR(two.std, one.std, 1e-12);
  EXPECT_THROW((void)evaluate_returns(make, nullptr, 0, 40), std::invalid_argument);
}

TEST(ReturnEvaluation, RecordsEachEpisodeInSeedOrderAndWritesThemAsCsv) {
  const auto make = [] { return std::make_unique<ConstantRewardEnv>(); };
  const int n = 5;
  const ReturnStats two = evaluate_returns(make, nullptr, n, 40, 2);  // split over two envs, still in order
  ASSERT_EQ(two.per_episode.size(), static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const EpisodeReturn& e = two.per_episode[static_cast<std::size_t>(i)];
    std::mt19937_64 rng(40 + i);
    const double u = std::uniform_real_distribution<double>(0.0, 1.0)(rng);
    EXPECT_EQ(e.seed, static_cast<std::uint64_t>(40 + i));
    EXPECT_NEAR(e.episode_return, 4.0 * u, 1e-12);
    EXPECT_EQ(e.length, 4);
    EXPECT_TRUE(e.truncated);  // the time limit, never a terminal state
    EXPECT_NEAR(e.last_reward, u, 1e-12);
    EXPECT_FALSE(e.goal_reached);
  }
  const std::string csv = episodes_csv(two);
  EXPECT_EQ(csv.rfind("seed,return,length,end,last_reward,goal\n", 0), 0u) << csv;
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), n + 1);
  char first[96];
  std::snprintf(first, sizeof first, "\n40,%.6f,4,truncated,%.6f,0\n", two.per_episode[0].episode_return,
                two.per_episode[0].last_reward);
  EXPECT_NE(csv.find(first), std::string::npos) << csv;
}

}  // namespace
}  // namespace perch::training
