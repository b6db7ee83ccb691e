#pragma once
// The training loop of thesis §5.1 (Fig. 5.1): TD3 (Alg. 4) on minibatches from R with HER
// (Alg. 5), demonstrations in R_D with BC + Q-filter (eq. 4.1–4.3), episodes that start from
// demonstration states some of the time (§4.2.3), Gaussian action noise and adaptive
// parameter-space noise (Appendix B.2).
//
// With schedule.threads = 2 the rollouts run on a second thread, overlapped with the updates: the
// rollout thread flies the latest published actor snapshot and hands finished episodes over a
// queue; the learner drains the queue into R between updates. The two throttle each other so the
// collected policy steps track warmup + env_steps_per_update · updates (whole episodes at a time).
// threads = 1 interleaves the same work on one thread and is bit-for-bit reproducible from the
// seed; threads = 2 is not (the episode/update interleaving depends on timing).

#include <atomic>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <random>
#include <vector>

#include "training/goal_env.h"
#include "training/incline_sampler.h"
#include "training/replay_buffer.h"
#include "training/rollout.h"
#include "training/td3.h"
#include "training/training_config.h"

namespace perch::training {

/// Counters of a run so far.
struct TrainerStatus {
  std::int64_t updates = 0;            ///< Q-function updates done
  std::int64_t env_steps = 0;          ///< policy steps collected (demos excluded)
  std::int64_t episodes = 0;           ///< training episodes collected
  std::int64_t demo_transitions = 0;   ///< transitions in R_D (demonstrations + DAgger labels)
  std::int64_t demos_rejected = 0;     ///< demonstrations flown again: they crashed (DemoConfig::keep_failed)
  double recent_goal_rate = 0.0;       ///< goal reached in the last 100 training episodes
  double recent_return = 0.0;          ///< mean return of the last 100 (tasks with their own reward)
  double parameter_noise_sigma = 0.0;  ///< current σ of eq. B.1
  Td3Stats last;                       ///< the latest update's numbers
  double mean_critic_loss = 0.0;       ///< since the previous callback
  double mean_q = 0.0;                 ///< since the previous callback
  double bc_active_fraction = 0.0;     ///< Q-filter pass rate since the previous callback
  /// With the success-driven incline curriculum (TaskConfig::incline_bins): each bin's goal rate
  /// over its window and its draw probability now; empty when it is off.
  std::vector<double> incline_success, incline_probability;
};

/// Policy dims of a task under a config (MLP or LSTM window, μ only with the omniscient critic).
[[nodiscard]] policy::PolicyDims policy_dims(const GoalTaskSpec& spec, const TrainingConfig& config);
/// The Td3Config a training config asks for.
[[nodiscard]] Td3Config td3_config(const TrainingConfig& config);

class Trainer {
 public:
  using EnvFactory = std::function<std::unique_ptr<GoalEnv>()>;

  Trainer(const TrainingConfig& config, EnvFactory make_env);
  ~Trainer();

  /// Fills R_D with demonstrator episodes (config.demos.episodes) and returns the transitions.
  std::int64_t collect_demonstrations();

  /// Runs until `updates_target` updates, or until *stop turns true (checked between updates and
  /// episodes). Calls `every(status)` on the learner thread each `every_updates` updates (and at
  /// the end, when updates happened since the last call); it may read the actor (snapshot()) and save.
  void run(std::int64_t updates_target, const std::atomic<bool>* stop, std::int64_t every_updates,
           const std::function<void(const TrainerStatus&)>& every);

  /// Episodes flown elsewhere (twin/trainer/dds_train.h: twin sets over DDS; TD3 is off-policy): stores
  /// one in R as a training episode, counted in env_steps, episodes and the recent goal rate.
  void add_external_episode(Episode episode, bool goal_reached);
  /// Up to `n` updates on R (and R_D) exactly as run() does them (snapshot every policy_delay,
  /// parameter noise adapted every 100 updates), without collecting anything. Does nothing while
  /// R is empty. Returns the updates done.
  std::int64_t update_external(std::int64_t n);

  [[nodiscard]] ActorSnapshot snapshot() const;
  [[nodiscard]] Td3& td3() { return *td3_; }
  [[nodiscard]] const Td3& td3() const { return *td3_; }
  [[nodiscard]] const TrainerStatus& status() const { return status_; }
  /// Restores counters and σ from a checkpoint (weights via td3().load()).
  void restore(std::int64_t updates, std::int64_t env_steps, double parameter_noise_sigma);
  [[nodiscard]] const GoalTaskSpec& spec() const { return spec_; }
  /// R_D (null before collect_demonstrations() or without demonstrations).
  [[nodiscard]] const ReplayBuffer* demo_buffer() const { return demos_.get(); }
  /// The exploration an episode collected after `updates` flies with: the Gaussian σ on its
  /// schedule (ExplorationConfig::action_noise_final), parameter noise σ, and with
  /// noise_free_probability none at all (the coin drawn from rng only when that is > 0).
  [[nodiscard]] ExplorationNoise exploration_noise(double sigma, std::int64_t updates, std::mt19937_64& rng) const;
  /// The same without the noise-free coin: what a noisy episode after `updates` flies with
  /// (uniform actions before the first update, with exploration.uniform_warmup). What the DDS
  /// trainer asks its sets to fly (twin/dds/trainer_demand_message.h), the coin drawn there.
  [[nodiscard]] ExplorationNoise exploration_at(double sigma, std::int64_t updates) const;
  /// Fraction of the budget (schedule.updates) done after `updates`, in [0, 1]: where every
  /// schedule and curriculum stands.
  [[nodiscard]] double progress(std::int64_t updates) const;

 private:
  struct Shared;
  // A training episode's start at progress f: a demo state (reset_probability) or a fresh draw,
  // its incline from the task's curriculum (TaskConfig::angle_curriculum_until or incline_bins).
  [[nodiscard]] EpisodeStart draw_start(GoalEnv& env, std::mt19937_64& rng, double f, bool& from_demo);
  [[nodiscard]] RolloutResult collect_episode(GoalEnv& env, const ActorSnapshot& snapshot, double sigma,
                                              std::int64_t updates, std::mt19937_64& rng);
  void learn_step(std::mt19937_64& rng);
  // After every update, whoever runs it (run() with one or two threads, update_external()):
  // the actor snapshot every policy_delay updates, parameter noise adapted every 100.
  void after_update();
  void adapt_parameter_noise();
  void publish_snapshot();
  // σ and the recent goal rate into status_.
  void refresh_status();
  // The updates the collected steps allow (schedule.env_steps_per_update, from the restore point).
  [[nodiscard]] std::int64_t allowed_env_steps(std::int64_t updates) const;
  // run(): the status callback with the means since the last one.
  void report(const std::function<void(const TrainerStatus&)>& every);
  void run_sequential(std::int64_t updates_target, const std::atomic<bool>* stop, std::int64_t every_updates,
                      const std::function<void(const TrainerStatus&)>& every);
  void run_overlapped(std::int64_t updates_target, const std::atomic<bool>* stop, std::int64_t every_updates,
                      const std::function<void(const TrainerStatus&)>& every);
  void add_episode(RolloutResult result);

  TrainingConfig config_;
  EnvFactory make_env_;
  std::unique_ptr<GoalEnv> env_;  // the learner thread's env (demos, threads = 1 rollouts)
  GoalTaskSpec spec_;
  policy::PolicyDims dims_;
  std::unique_ptr<Td3> td3_;
  ReplayBuffer replay_;
  std::unique_ptr<ReplayBuffer> demos_;  // R_D: the demonstrations, then DAgger episodes
  // Per demonstration, the states a training episode may start from (§4.2.3); immutable
  // after collect_demonstrations().
  std::vector<std::vector<EpisodeStart>> demo_resets_;
  // The success-driven incline curriculum (TaskConfig::incline_bins > 0), else null.
  std::unique_ptr<InclineSampler> inclines_;
  HerParams her_;
  Td3Batch batch_, demo_batch_;
  std::mt19937_64 rng_;
  double sigma_;
  TrainerStatus status_;
  std::unique_ptr<Shared> shared_;
  // Accumulators between callbacks.
  double sum_critic_loss_ = 0.0, sum_q_ = 0.0;
  std::int64_t n_updates_acc_ = 0, bc_active_acc_ = 0, bc_total_acc_ = 0;
  std::int64_t resume_updates_ = 0, resume_env_steps_ = 0;  // counters at restore()
  std::deque<bool> recent_goal_;                            // goal reached, last 100 training episodes
  std::deque<double> recent_return_;                        // their returns (RolloutResult::episode_return)
};

}  // namespace perch::training
