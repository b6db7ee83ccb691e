#include "training/ppo_trainer.h"

#include <stdexcept>

namespace perch::training {

namespace {

constexpr std::size_t kRecentEpisodes = 100;

policy::NetworkSpec ppo_spec(const GoalTaskSpec& spec, const TrainingConfig& config, int output_dim) {
  policy::NetworkSpec s;
  s.step_input_dim = spec.goal_dim + spec.obs_dim;
  s.goal_dim = spec.goal_dim;
  s.late_input_dim = 0;
  s.hidden = config.network.hidden;
  s.last_hidden = config.network.last_hidden;
  s.layers = config.network.layers;
  s.output_dim = output_dim;
  s.window = config.network.history;
  s.recurrent = config.network.kind == "lstm";
  s.layer_norm = false;
  s.head = policy::Head::kLinear;
  policy::validate(s);
  return s;
}

void push_recent(std::deque<double>& d, double v) {
  d.push_back(v);
  if (d.size() > kRecentEpisodes) d.pop_front();
}

double mean_of(const std::deque<double>& d) {
  double s = 0.0;
  for (double v : d) s += v;
  return d.empty() ? 0.0 : s / static_cast<double>(d.size());
}

}  // namespace

policy::NetworkSpec ppo_actor_spec(const GoalTaskSpec& spec, const TrainingConfig& config) {
  return ppo_spec(spec, config, spec.action_dim);
}

policy::NetworkSpec ppo_value_spec(const GoalTaskSpec& spec, const TrainingConfig& config) {
  return ppo_spec(spec, config, 1);
}

PpoTrainer::PpoTrainer(const TrainingConfig& config, const EnvFactory& make_env) : config_(config), rng_(config.seed) {
  if (!(config.network.kind == "lstm" || (config.network.kind == "mlp" && config.network.history == 1))) {
    throw std::invalid_argument("ppo: network.kind \"mlp\" with history 1, or \"lstm\", got kind \"" +
                                config.network.kind + "\", history " + std::to_string(config.network.history));
  }
  validate(config.ppo);
  const PpoConfig& c = config.ppo;
  slots_.resize(static_cast<std::size_t>(c.envs));
  for (Slot& s : slots_) s.env = make_env();
  const GoalTaskSpec& spec = slots_[0].env->spec();
  ppo_ = std::make_unique<Ppo>(c, ppo_actor_spec(spec, config), ppo_value_spec(spec, config),
                               config.seed * 0x9E3779B97F4A7C15ULL + 1);
  const int in = spec.goal_dim + spec.obs_dim, T = config.network.history;
  rollout_.resize(in, spec.action_dim, c.envs, c.steps_per_env, T);
  step_input_.resize(static_cast<Eigen::Index>(in) * T, c.envs);
  one_input_.resize(static_cast<Eigen::Index>(in) * T, 1);
  for (Slot& s : slots_) s.window.resize(in, T);
  for (Slot& s : slots_) begin_episode(s);
}

ActorSnapshot PpoTrainer::snapshot() const { return {ppo_->actor().spec(), ppo_->actor().params()}; }

void PpoTrainer::begin_episode(Slot& slot) {
  slot.start = slot.env->sample_start(rng_, -1.0);
  slot.env->reset(slot.start);
  advance(slot, true);
  slot.t = 0;
  slot.episode_return = 0.0;
  slot.goal_reached = false;
}

void PpoTrainer::advance(Slot& slot, bool first) {
  const GoalTaskSpec& spec = slot.env->spec();
  Eigen::VectorXd obs(spec.obs_dim);
  spec.observe(slot.env->observed_features(), slot.start.goal, obs);
  const Eigen::Index T = slot.window.cols();
  // Shift one step and append [g; obs] (PolicyInference's rule; an episode's first step fills the window).
  for (Eigen::Index t = 0; t + 1 < T; ++t) slot.window.col(t) = slot.window.col(t + 1);
  auto newest = slot.window.col(T - 1);
  newest.head(spec.goal_dim) = slot.start.goal.cast<float>();
  newest.tail(spec.obs_dim) = obs.cast<float>();
  if (first) {
    for (Eigen::Index t = 0; t + 1 < T; ++t) slot.window.col(t) = newest;
  }
}

void PpoTrainer::observe(const Slot& slot, Eigen::Ref<Eigen::VectorXf> column) const {
  column = Eigen::Map<const Eigen::VectorXf>(slot.window.data(), slot.window.size());
}

void PpoTrainer::step_slot(Slot& slot, const Eigen::VectorXd& action, Eigen::Index i) {
  GoalEnv& env = *slot.env;
  const GoalTaskSpec& spec = env.spec();
  const StepStatus status = env.step(action);
  ++slot.t;
  advance(slot, false);
  const bool counts = env.goal_counts();
  const bool goal = counts && spec.reward(env.achieved_goal(), slot.start.goal) > 0.5;
  double r = env.has_step_reward() ? env.step_reward() : (goal ? 1.0 : 0.0);
  slot.episode_return += r;
  slot.goal_reached = slot.goal_reached || goal;
  const bool ended = counts && !goal && spec.ends && spec.ends(env.achieved_goal(), slot.start.goal);
  const bool terminal = status == StepStatus::kTerminal || (goal && spec.goal_is_terminal) || !counts || ended;
  const bool truncated = !terminal && (status == StepStatus::kTimeLimit || slot.t >= env.max_steps());
  if (truncated) {
    // A time limit is not a terminal state: bootstrap from V(s_{t+1}) (SB3's rule).
    observe(slot, one_input_.col(0));
    ppo_->values(one_input_, one_value_);
    r += config_.ppo.gamma * one_value_(0, 0);
  }
  rollout_.reward(0, i) = static_cast<float>(r);
  rollout_.done(0, i) = terminal || truncated ? 1.0f : 0.0f;
  if (terminal || truncated) {
    push_recent(recent_return_, slot.episode_return);
    push_recent(recent_goal_, slot.goal_reached ? 1.0 : 0.0);
    ++status_.episodes;
    begin_episode(slot);
  }
}

void PpoTrainer::collect() {
  const int envs = config_.ppo.envs;
  for (int t = 0; t < config_.ppo.steps_per_env; ++t) {
    const Eigen::Index c0 = static_cast<Eigen::Index>(t) * envs;
    for (int e = 0; e < envs; ++e) observe(slots_[static_cast<std::size_t>(e)], step_input_.col(e));
    ppo_->sample(step_input_, rng_, step_action_, step_logp_, step_value_);
    rollout_.input.middleCols(c0, envs) = step_input_;
    rollout_.action.middleCols(c0, envs) = step_action_;
    rollout_.log_prob.middleCols(c0, envs) = step_logp_;
    rollout_.value.middleCols(c0, envs) = step_value_;
    for (int e = 0; e < envs; ++e) {
      const Eigen::VectorXd a = step_action_.col(e).cast<double>().cwiseMax(-1.0).cwiseMin(1.0);
      step_slot(slots_[static_cast<std::size_t>(e)], a, c0 + e);
    }
    status_.env_steps += envs;
  }
  for (int e = 0; e < envs; ++e) observe(slots_[static_cast<std::size_t>(e)], step_input_.col(e));
  ppo_->values(step_input_, step_value_);
  rollout_.last_value = step_value_;
  compute_gae(rollout_, config_.ppo.gamma, config_.ppo.gae_lambda);
}

void PpoTrainer::run(const std::atomic<bool>* stop, const std::function<void(const PpoStatus&)>& every) {
  const PpoConfig& c = config_.ppo;
  std::int64_t next_eval = (status_.env_steps / c.eval_every_env_steps + 1) * c.eval_every_env_steps;
  bool reported = true;
  while (status_.env_steps < c.env_steps && !(stop != nullptr && stop->load())) {
    collect();
    status_.last = ppo_->update(rollout_);
    ++status_.rollouts;
    status_.gradient_steps += status_.last.gradient_steps;
    status_.recent_return = mean_of(recent_return_);
    status_.recent_goal_rate = mean_of(recent_goal_);
    reported = false;
    if (status_.env_steps >= next_eval) {
      while (next_eval <= status_.env_steps) next_eval += c.eval_every_env_steps;
      if (every) every(status_);
      reported = true;
    }
  }
  if (!reported && every) every(status_);
}

}  // namespace perch::training
