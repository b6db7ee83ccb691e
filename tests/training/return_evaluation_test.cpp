#include "training/return_evaluation.h"

#include <cmath>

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

}  // namespace
}  // namespace perch::training
