#pragma once
// One recorded episode, the unit the replay buffers store so that HER (Alg. 5) can relabel any
// transition with a goal achieved later in the same episode.
//
// Layout (L = number of transitions): columns t = 0..L of `features` and `achieved_goal` are the
// states s_0..s_L; column t of `action` is a_t, taken in s_t and leading to s_{t+1}. Features are
// the goal-independent per-state quantities the observation is built from (see GoalTaskSpec), so a
// relabelled goal only changes the goal-relative parts of the observation.

#include <functional>

#include <Eigen/Core>

namespace perch::training {

/// How an episode ended, which decides the bootstrap of its last transition.
enum class EpisodeEnd {
  kTerminal,   ///< a terminal state (forbidden sphere, camera contact, out of bounds): no bootstrap
  kTruncated,  ///< the time limit: not a property of the state, bootstrapped (design.md §5)
};

struct Episode {
  Eigen::MatrixXd features;  ///< feature_dim × (L+1)
  /// feature_dim × (L+1), or empty when the policy saw the truth: the features of what it
  /// observed in s_t (GoalEnv::observed_features: sensor noise and latency). The actor's and the
  /// critics' observations are built from these; rewards, HER goals and resets use the truth.
  Eigen::MatrixXd observed_features;
  Eigen::MatrixXd achieved_goal;  ///< goal_dim × (L+1): the goal each state achieves
  Eigen::MatrixXd action;         ///< action_dim × L, each in [−1, 1]
  /// 1 × L, or empty: the task's own reward of each transition (GoalEnv::step_reward, the
  /// reference suite's dense rewards). Under the episode's own goal it is the reward; a
  /// hindsight goal's reward is still GoalTaskSpec::reward of the achieved goal.
  Eigen::RowVectorXd reward;
  /// action_dim × L, or empty: the demonstrator's action in s_t while another policy flew the
  /// episode (DAgger labels, Ross et al. 2011; DemoConfig::dagger). When present it, not `action`,
  /// is the behaviour-cloning target of s_t; `action` stays what was flown (the critic's a_t).
  Eigen::MatrixXd expert_action;
  Eigen::VectorXd goal;        ///< goal_dim: the goal the episode was flown toward
  Eigen::VectorXd privileged;  ///< μ, the drawn dynamics (omniscient critic); may be empty
  Eigen::VectorXd context;     ///< what else rebuilds the episode's world (task-defined, e.g.
                               ///< incline and plate offset), for resets to demo states
  EpisodeEnd end = EpisodeEnd::kTruncated;
  /// false: the last state s_L may not count as reaching any goal, its own or a hindsight one
  /// (the landing task's step into contact: the benchmark judges the goal before contact only,
  /// TaskConfig::reward_before_contact). Its transition then has reward 0, and HER never picks
  /// s_L as a hindsight goal.
  bool last_state_counts = true;
  /// A recorded demonstration flown with exploration noise (DemoConfig::clean_labels): its BC
  /// target is the clean label (expert_action) under its own goal and, per label_under_hindsight,
  /// the label or the flown action (the one that reached it) under a hindsight goal. false for
  /// DAgger episodes, whose labels count under their own goal only.
  bool demonstration = false;
  /// For a demonstration: under a hindsight goal too the clean label is the BC target
  /// (DemoConfig::clean_label_under_hindsight); false, the flown action is.
  bool label_under_hindsight = true;

  [[nodiscard]] int length() const { return static_cast<int>(action.cols()); }
};

/// What the buffers, HER and batch assembly need to know about a goal-conditioned task.
struct GoalTaskSpec {
  int feature_dim = 0;
  int goal_dim = 0;
  int obs_dim = 0;
  int action_dim = 0;
  int privileged_dim = 0;
  /// Sparse reward r(achieved, desired) ∈ {0, 1} (eq. 6.1–6.2 for the landing task).
  std::function<double(const Eigen::Ref<const Eigen::VectorXd>& achieved,
                       const Eigen::Ref<const Eigen::VectorXd>& desired)>
      reward;
  /// Observation of a state's features under a goal (goal-relative parts recomputed on relabel).
  std::function<void(const Eigen::Ref<const Eigen::VectorXd>& features, const Eigen::Ref<const Eigen::VectorXd>& goal,
                     Eigen::Ref<Eigen::VectorXd> obs)>
      observe;
  /// Reaching the goal ends the episode: a transition with reward 1 is terminal (not
  /// bootstrapped). The value then reads as the discounted probability of reaching the goal.
  bool goal_is_terminal = true;
  /// Optional: whether a state ends the episode under a goal whatever its reward (a failed
  /// terminal where the reward is 0), judged for relabelled goals as for the episode's own. The
  /// landing task's commit_drop_speed_mps: the benchmark's perch commit fires in the contract's
  /// goal box, so a state there whose drop would be too hard is a failure, not a waypoint. Empty:
  /// only a reward of 1 ends an episode this way.
  std::function<bool(const Eigen::Ref<const Eigen::VectorXd>& achieved,
                     const Eigen::Ref<const Eigen::VectorXd>& desired)>
      ends;
};

}  // namespace perch::training
