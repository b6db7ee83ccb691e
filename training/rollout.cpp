#include "training/rollout.h"

#include <vector>

#include "policy/param_noise.h"

namespace perch::training {

ActorRunner::ActorRunner(const ActorSnapshot& snapshot, const ExplorationNoise& noise, std::mt19937_64& rng)
    : noise_(noise) {
  if (noise.parameter_noise_sigma > 0.0) {
    // Appendix B.2: explore with a perturbed copy; LayerNorm keeps one σ meaningful for all layers.
    policy::Network<float> clean(snapshot.spec, 1);
    clean.set_params(snapshot.params);
    policy::Network<float> perturbed(snapshot.spec, 1);
    policy::perturb(clean, static_cast<float>(noise.parameter_noise_sigma), rng, perturbed);
    inference_ = std::make_unique<policy::PolicyInference>(snapshot.spec, perturbed.params());
  } else {
    inference_ = std::make_unique<policy::PolicyInference>(snapshot.spec, snapshot.params);
  }
  state_ = inference_->make_state();
  goal_f_.resize(inference_->goal_dim());
  obs_f_.resize(inference_->obs_dim());
  action_f_.resize(inference_->act_dim());
}

void ActorRunner::reset() { policy::PolicyInference::reset(state_); }

Eigen::VectorXd ActorRunner::act(const Eigen::VectorXd& goal, const Eigen::VectorXd& obs, std::mt19937_64& rng) {
  goal_f_ = goal.cast<float>();
  obs_f_ = obs.cast<float>();
  Eigen::VectorXd a = Eigen::VectorXd::Zero(action_f_.size());
  if (inference_->act(goal_f_.data(), obs_f_.data(), state_, action_f_.data()) == policy::InferenceStatus::kOk) {
    a = action_f_.cast<double>();
  }
  if (noise_.random_action_probability > 0.0 && std::bernoulli_distribution(noise_.random_action_probability)(rng)) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int i = 0; i < a.size(); ++i) a[i] = u(rng);
    return a;
  }
  if (noise_.action_noise > 0.0) {
    std::normal_distribution<double> n(0.0, noise_.action_noise);
    for (int i = 0; i < a.size(); ++i) a[i] += n(rng);
  }
  return a.cwiseMax(-1.0).cwiseMin(1.0);
}

RolloutResult run_episode(GoalEnv& env, const EpisodeStart& start, const ActionSource& source,
                          const ActionSource* expert) {
  const GoalTaskSpec& spec = env.spec();
  env.reset(start);
  std::vector<Eigen::VectorXd> features{env.features()};
  // What the policy saw, where the task's observation channel is not the truth (Episode::observed_features).
  const bool record_observed = !env.observation_is_truth();
  std::vector<Eigen::VectorXd> observed;
  if (record_observed) observed.push_back(env.observed_features());
  std::vector<Eigen::VectorXd> achieved{env.achieved_goal()};
  std::vector<Eigen::VectorXd> actions, labels;
  const bool own_reward = env.has_step_reward();
  std::vector<double> rewards;
  RolloutResult result;
  result.episode.end = EpisodeEnd::kTruncated;
  Eigen::VectorXd obs(spec.obs_dim);
  for (int t = 0; t < env.max_steps(); ++t) {
    spec.observe(record_observed ? observed.back() : features.back(), start.goal, obs);
    if (expert != nullptr) labels.push_back((*expert)(env, start.goal, obs).cwiseMax(-1.0).cwiseMin(1.0));
    const Eigen::VectorXd a = source(env, start.goal, obs).cwiseMax(-1.0).cwiseMin(1.0);
    const StepStatus status = env.step(a);
    actions.push_back(a);
    if (own_reward) {
      rewards.push_back(env.step_reward());
      result.episode_return += rewards.back();
    }
    features.push_back(env.features());
    if (record_observed) observed.push_back(env.observed_features());
    achieved.push_back(env.achieved_goal());
    const bool counts = env.goal_counts();
    if (!counts) result.episode.last_state_counts = false;
    if (counts && spec.reward(achieved.back(), start.goal) > 0.5) {
      result.goal_reached = true;
      if (spec.goal_is_terminal) break;
    } else if (counts && spec.ends && spec.ends(achieved.back(), start.goal)) {
      result.episode.end = EpisodeEnd::kTerminal;  // the goal's end without its reward: a failure
      break;
    }
    if (status == StepStatus::kTerminal) {
      result.episode.end = EpisodeEnd::kTerminal;
      break;
    }
    if (status == StepStatus::kTimeLimit) break;  // a truncation: end stays kTruncated
    // A state that may not count ends the episode in the tasks that have one (contact); if one
    // goes on anyway, only the last state is marked, so stop here and keep the mark true.
    if (!counts) break;
  }
  // Pack the columns (s_0..s_L, a_0..a_{L−1}).
  Episode& ep = result.episode;
  const int n = static_cast<int>(actions.size());
  ep.features.resize(spec.feature_dim, n + 1);
  ep.achieved_goal.resize(spec.goal_dim, n + 1);
  ep.action.resize(spec.action_dim, n);
  if (expert != nullptr) ep.expert_action.resize(spec.action_dim, n);
  if (record_observed) ep.observed_features.resize(spec.feature_dim, n + 1);
  if (own_reward) ep.reward = Eigen::Map<const Eigen::RowVectorXd>(rewards.data(), n);
  for (int t = 0; t <= n; ++t) {
    ep.features.col(t) = features[t];
    if (record_observed) ep.observed_features.col(t) = observed[t];
    ep.achieved_goal.col(t) = achieved[t];
    if (t < n) ep.action.col(t) = actions[t];
    if (t < n && expert != nullptr) ep.expert_action.col(t) = labels[t];
  }
  ep.goal = start.goal;
  ep.privileged = start.privileged;
  ep.context = start.context;
  return result;
}

}  // namespace perch::training
