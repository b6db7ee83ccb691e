// TrainerDemand_ (twin/dds/trainer_demand_message.h): the fields a trainer writes, the checks a
// reader runs, and a new episode's exploration drawn from a demand as the in-process trainer
// draws it (Trainer::exploration_noise): the noise-free coin, never during the uniform warm-up.
#include "twin/dds/trainer_demand_message.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace perch::twin {
namespace {

training::ExplorationNoise noise(double action, double parameter, double random) {
  training::ExplorationNoise n;
  n.action_noise = action;
  n.parameter_noise_sigma = parameter;
  n.random_action_probability = random;
  return n;
}

TEST(TrainerDemandMessage, CarriesTheCountersTheRequestAndTheExploration) {
  const TrainerDemandMsg m = to_message(1200, 2500, true, noise(0.08, 0.05, 0.01), 0.1, 0.75);
  EXPECT_EQ(m.updates(), 1200u);
  EXPECT_EQ(m.policy_steps(), 2500u);
  EXPECT_TRUE(m.more_data());
  EXPECT_DOUBLE_EQ(m.action_noise(), 0.08);
  EXPECT_DOUBLE_EQ(m.parameter_noise_sigma(), 0.05);
  EXPECT_DOUBLE_EQ(m.random_action_probability(), 0.01);
  EXPECT_DOUBLE_EQ(m.noise_free_probability(), 0.1);
  EXPECT_DOUBLE_EQ(m.tolerance_scale(), 0.75);
  EXPECT_EQ(check(m), "");
}

TEST(TrainerDemandMessage, BadFieldsAreNamed) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto why = [](TrainerDemandMsg m) { return check(m); };
  TrainerDemandMsg m = to_message(0, 0, true, noise(0.1, 0.0, 0.0), 0.0, 1.0);
  m.action_noise(nan);
  EXPECT_NE(why(m).find("action_noise must be finite and >= 0, got nan"), std::string::npos) << why(m);
  m = to_message(0, 0, true, noise(0.1, -0.2, 0.0), 0.0, 1.0);
  EXPECT_NE(why(m).find("parameter_noise_sigma must be finite and >= 0, got -0.2"), std::string::npos) << why(m);
  m = to_message(0, 0, true, noise(0.1, 0.0, 1.5), 0.0, 1.0);
  EXPECT_NE(why(m).find("random_action_probability must be in [0, 1], got 1.5"), std::string::npos) << why(m);
  m = to_message(0, 0, true, noise(0.1, 0.0, 0.0), nan, 1.0);
  EXPECT_NE(why(m).find("noise_free_probability must be in [0, 1], got nan"), std::string::npos) << why(m);
  m = to_message(0, 0, true, noise(0.1, 0.0, 0.0), 0.0, 0.0);
  EXPECT_NE(why(m).find("tolerance_scale must be finite and > 0, got 0"), std::string::npos) << why(m);
  m.tolerance_scale(nan);
  EXPECT_NE(why(m).find("tolerance_scale must be finite and > 0, got nan"), std::string::npos) << why(m);
}

TEST(TrainerDemandMessage, EpisodesAreNoiseFreeAtTheDemandsShare) {
  const TrainerDemandMsg m = to_message(100, 200, true, noise(0.1, 0.05, 0.0), 0.3, 1.0);
  std::mt19937_64 rng(7);
  int noise_free = 0;
  constexpr int kEpisodes = 20000;
  for (int i = 0; i < kEpisodes; ++i) {
    const training::ExplorationNoise e = episode_exploration(m, rng);
    if (e.action_noise == 0.0 && e.parameter_noise_sigma == 0.0) {
      ++noise_free;
      EXPECT_EQ(e.random_action_probability, 0.0);
    } else {
      EXPECT_DOUBLE_EQ(e.action_noise, 0.1);
      EXPECT_DOUBLE_EQ(e.parameter_noise_sigma, 0.05);
    }
  }
  // Binomial(20000, 0.3): std 65; 5 std either side.
  EXPECT_NEAR(noise_free, 0.3 * kEpisodes, 325);
}

TEST(TrainerDemandMessage, WarmUpEpisodesAreUniformAndNeverNoiseFree) {
  const TrainerDemandMsg m = to_message(0, 0, true, noise(0.0, 0.0, 1.0), 1.0, 1.0);
  std::mt19937_64 rng(3);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(episode_exploration(m, rng).random_action_probability, 1.0);
}

TEST(TrainerDemandMessage, NoNoiseFreeShareDrawsNothing) {
  // As in-process: the coin is drawn only when the share is > 0, so the stream of draws is the
  // same as without the option.
  const TrainerDemandMsg m = to_message(5, 5, true, noise(0.2, 0.0, 0.0), 0.0, 1.0);
  std::mt19937_64 rng(11), untouched(11);
  EXPECT_DOUBLE_EQ(episode_exploration(m, rng).action_noise, 0.2);
  EXPECT_EQ(rng(), untouched());
}

}  // namespace
}  // namespace perch::twin
