// PPO's on-policy loop end to end: it learns the point mass from its sparse reward alone, its
// counters add up, and a seed reproduces a run bit for bit.
#include "training/ppo_trainer.h"

#include <chrono>

#include <gtest/gtest.h>

#include "policy/policy_inference.h"
#include "tests/training/point_mass_env.h"
#include "training/return_evaluation.h"

namespace perch::training {
namespace {

TrainingConfig point_mass_ppo(std::int64_t env_steps) {
  TrainingConfig c;
  c.seed = 4;
  c.algo = "ppo";
  c.network.hidden = 64;
  c.ppo.envs = 8;
  c.ppo.steps_per_env = 128;
  c.ppo.minibatch = 128;
  c.ppo.epochs = 10;
  c.ppo.gamma = 0.95;
  c.ppo.gae_lambda = 0.95;
  c.ppo.entropy_coef = 0.0;
  c.ppo.learning_rate = 1e-3;
  c.ppo.env_steps = env_steps;
  c.ppo.eval_every_env_steps = 8192;
  return c;
}

const PpoTrainer::EnvFactory kPointMass = [] { return std::make_unique<testing::PointMassEnv>(); };

TEST(PpoTrainer, LearnsThePointMassFromTheSparseReward) {
  const auto t0 = std::chrono::steady_clock::now();
  PpoTrainer trainer(point_mass_ppo(81920), kPointMass);
  const ActorSnapshot first = trainer.snapshot();
  const double before = evaluate_returns(kPointMass, &first, 200, 555, 1).goal_rate;
  trainer.run(nullptr, [&](const PpoStatus& s) {
    std::printf("  %lld env steps: train goal rate %.2f, σ %.3f, KL %.4f\n", static_cast<long long>(s.env_steps),
                s.recent_goal_rate, s.last.std, s.last.approx_kl);
  });
  const ActorSnapshot last = trainer.snapshot();
  const double after = evaluate_returns(kPointMass, &last, 200, 555, 1).goal_rate;
  std::printf("point mass (PPO): goal rate %.3f → %.3f in %.1f s\n", before, after,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  EXPECT_LT(before, 0.3);
  EXPECT_GE(after, 0.9);
}

TEST(PpoTrainer, CountersAddUpAndReportsComeOnSchedule) {
  TrainingConfig c = point_mass_ppo(3 * 8 * 128);
  c.ppo.eval_every_env_steps = 2 * 8 * 128;
  PpoTrainer trainer(c, kPointMass);
  std::vector<std::int64_t> reported;
  trainer.run(nullptr, [&](const PpoStatus& s) { reported.push_back(s.env_steps); });
  const PpoStatus& s = trainer.status();
  EXPECT_EQ(s.env_steps, 3 * 8 * 128);
  EXPECT_EQ(s.rollouts, 3);
  EXPECT_EQ(s.gradient_steps, 3 * 10 * 8);  // 1024 samples / 128 per minibatch × 10 epochs
  // 20-step episodes at most: at least 8 envs × 128 / 20 per rollout finish.
  EXPECT_GE(s.episodes, 3 * 8 * 128 / 20);
  EXPECT_EQ(reported, (std::vector<std::int64_t>{2048, 3072}));
}

TEST(PpoTrainer, ASeedReproducesTheRun) {
  const TrainingConfig c = point_mass_ppo(2 * 8 * 128);
  PpoTrainer a(c, kPointMass), b(c, kPointMass);
  a.run(nullptr, {});
  b.run(nullptr, {});
  EXPECT_EQ(a.snapshot().params, b.snapshot().params);
  TrainingConfig other = c;
  other.seed = 5;
  PpoTrainer d(other, kPointMass);
  d.run(nullptr, {});
  EXPECT_NE(a.snapshot().params, d.snapshot().params);
}

TEST(PpoTrainer, RefusesAnMlpWithHistory) {
  TrainingConfig c = point_mass_ppo(1024);
  c.network.history = 8;
  EXPECT_THROW(PpoTrainer(c, kPointMass), std::invalid_argument);
}

// The recurrent variant trains on the windows PolicyInference runs: the actor's mean on each
// stored window equals what PolicyInference says when fed the episode step by step.
TEST(PpoTrainer, RecurrentWindowsAreWhatPolicyInferenceSees) {
  TrainingConfig c = point_mass_ppo(4 * 64);
  c.network.kind = "lstm";
  c.network.history = 4;
  c.network.hidden = 16;
  c.ppo.envs = 4;
  c.ppo.steps_per_env = 64;
  c.ppo.minibatch = 64;
  PpoTrainer trainer(c, kPointMass);
  trainer.run(nullptr, {});  // one rollout and its update; both sides below use the updated actor
  const PpoRollout& r = trainer.rollout();
  const ActorSnapshot actor = trainer.snapshot();
  policy::PolicyInference inference(actor.spec, actor.params);
  policy::InferenceState state = inference.make_state();
  policy::Network<float> net(actor.spec, 1);
  net.set_params(actor.params);
  const int in = actor.spec.step_input_dim, T = actor.spec.window;
  int compared = 0, episodes = 0;
  for (int t = 0; t < r.steps; ++t) {
    const Eigen::Index i = static_cast<Eigen::Index>(t) * r.envs;  // env 0
    Mat<float> x(in, T), y(2, 1), late(0, 1);
    for (int k = 0; k < T; ++k) x.col(k) = r.input.col(i).segment(k * in, in);
    net.forward(x, late, 1, y);
    const Eigen::VectorXf newest = x.col(T - 1);
    float a[2];
    ASSERT_EQ(inference.act(newest.data(), newest.data() + 2, state, a), policy::InferenceStatus::kOk);
    EXPECT_NEAR(a[0], y(0, 0), 1e-5f) << "step " << t;
    EXPECT_NEAR(a[1], y(1, 0), 1e-5f) << "step " << t;
    ++compared;
    if (r.done(0, i) > 0.5f) {
      policy::PolicyInference::reset(state);
      ++episodes;
    }
  }
  EXPECT_EQ(compared, 64);
  EXPECT_GE(episodes, 2);  // the comparison crossed episode starts (the window's padding)
}

}  // namespace
}  // namespace perch::training
