#include "policy/policy_inference.h"

#include <gtest/gtest.h>

#include "malloc_counter.h"
#include "policy/architectures.h"
#include "policy/weight_file.h"
#include "tests/temp_path.h"

namespace perch::policy {
namespace {

PolicyDims dims() {
  PolicyDims d;
  d.goal_dim = 3;
  d.obs_dim = 4;
  d.act_dim = 2;
  d.hidden = 16;
  d.window = 4;
  return d;
}

TEST(PolicyInference, MatchesTheBatchedActorOnTheSameWindow) {
  Network<float> actor(actor_spec(dims()), 1);
  std::mt19937_64 rng(1);
  actor.init(rng);
  actor.mutable_params() *= 3.0f;  // make actions clearly non-zero
  const auto path = perch::test::temp_path("perch_inference_test.pnw");
  save_weights(actor, path);
  PolicyInference policy(path);
  std::filesystem::remove(path);
  InferenceState state = policy.make_state();

  // Episode of 6 steps; after each, the window is the last 4 inputs (first one repeated).
  std::normal_distribution<float> n(0.0f, 1.0f);
  const int T = 4, S = 7;
  Mat<float> goal(3, 1), history(S, 6);
  for (int i = 0; i < 3; ++i) goal(i) = n(rng);
  for (Eigen::Index i = 0; i < history.size(); ++i) history.data()[i] = n(rng);
  for (int k = 0; k < 6; ++k) {
    Mat<float> obs = history.col(k).tail(4);
    float action[2];
    ASSERT_EQ(policy.act(goal.data(), obs.data(), state, action), InferenceStatus::kOk);
    Mat<float> window(S, T), none(0, 1), expected(2, 1);
    for (int t = 0; t < T; ++t) {
      const int src = std::max(0, k - (T - 1) + t);
      window.col(t).head(3) = goal;
      window.col(t).tail(4) = history.col(src).tail(4);
    }
    actor.forward(window, none, 1, expected);
    EXPECT_NEAR(action[0], expected(0), 1e-6);
    EXPECT_NEAR(action[1], expected(1), 1e-6);
  }
}

TEST(PolicyInference, ActDoesNotAllocateAndRejectsNonFiniteInput) {
  Network<float> actor(actor_spec(dims()), 1);
  std::mt19937_64 rng(2);
  actor.init(rng);
  PolicyInference policy(actor.spec(), actor.params());
  InferenceState state = policy.make_state();
  const float goal[3] = {0.1f, 0.2f, 0.3f};
  float obs[4] = {0.0f, 1.0f, 0.0f, -1.0f};
  float action[2];
  ASSERT_EQ(policy.act(goal, obs, state, action), InferenceStatus::kOk);
  const long allocations = testing::count_allocations([&] {
    for (int k = 0; k < 10; ++k) (void)policy.act(goal, obs, state, action);
  });
  if (testing::kCountsAllocations) EXPECT_EQ(allocations, 0);  // not counted under AddressSanitizer
  obs[2] = std::numeric_limits<float>::infinity();
  EXPECT_EQ(policy.act(goal, obs, state, action), InferenceStatus::kNonFiniteInput);
}

TEST(PolicyInference, RejectsACritic) {
  Network<float> critic(critic_spec(dims()), 1);
  EXPECT_THROW(PolicyInference(critic.spec(), critic.params()), WeightFileError);
}

}  // namespace
}  // namespace perch::policy
