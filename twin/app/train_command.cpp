// `perch train`: TD3 + HER + demonstrations on the landing task (or a reference-suite env,
// TrainingConfig::env), into a run directory.
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include <CLI/CLI.hpp>

#include "physics/data_dir.h"
#include "policy/weight_file.h"
#include "training/landing_benchmark.h"
#include "training/landing_task.h"
#include "training/ppo_trainer.h"
#include "training/reference/reference_envs.h"
#include "training/return_evaluation.h"
#include "training/run_directory.h"
#include "training/trainer.h"
#include "twin/app/command.h"
#include "twin/dds/dds_waiter.h"
#include "twin/trainer/dds_train.h"

namespace {

namespace fs = std::filesystem;
using namespace perch::training;
namespace reference = perch::training::reference;

// Ctrl-C: the handler only sets the flag; the training loop checks it between updates and leaves
// a checkpoint and final weights behind.
std::atomic<bool> g_stop{false};
extern "C" void on_sigint(int) { g_stop.store(true); }

const std::vector<double> kProgressAngles = {M_PI / 8.0, M_PI / 4.0};

std::string angle_key(double a) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6f", a);
  return buf;
}

// The evaluation's columns of a progress row: the return for the reference suite, success,
// goal and landing rates at π/8 and π/4 for the landing task.
std::vector<std::string> eval_columns(const TrainingConfig& config) {
  if (reference::is_reference_env(config)) return {"eval_return_mean", "eval_return_std", "eval_goal_rate"};
  std::vector<std::string> cols;
  for (double a : kProgressAngles) {
    for (const char* c : {"success_", "goal_reached_", "landed_"}) cols.push_back(c + angle_key(a));
  }
  return cols;
}

// PPO's rows (q_updates is its gradient steps, the plot's x axis; docs/rl-reference.md).
std::vector<std::string> ppo_metric_columns(const TrainingConfig& config) {
  std::vector<std::string> cols = {"q_updates",   "env_steps",    "episodes",       "wall_s",    "env_steps_per_s",
                                   "policy_loss", "value_loss",   "entropy",        "approx_kl", "clip_fraction",
                                   "policy_std",  "train_return", "train_goal_rate"};
  for (const std::string& c : eval_columns(config)) cols.push_back(c);
  return cols;
}

std::vector<std::string> metric_columns(const TrainingConfig& config) {
  if (config.algo == "ppo") return ppo_metric_columns(config);
  std::vector<std::string> cols = {"q_updates",      "env_steps",          "episodes",
                                   "wall_s",         "updates_per_s",      "critic_loss",
                                   "q_mean",         "bc_active_fraction", "parameter_noise_sigma",
                                   "train_goal_rate"};
  // The reference suite is judged by its return (docs/rl-reference.md).
  if (reference::is_reference_env(config)) cols.push_back("train_return");
  for (const std::string& c : eval_columns(config)) cols.push_back(c);
  return cols;
}

struct TrainOptions {
  std::string config = (perch::physics::data_dir() / "training" / "configs" / "default.toml").string();
  std::int64_t seed = -1;
  std::int64_t updates = -1;
  std::int64_t env_steps = -1;  // PPO's budget (ppo.env_steps)
  std::string out;
  std::string resume;
  int threads = 0;
  bool quiet = false;
  std::string source = "local";      // local: in-process rollouts; dds: twin sets over DDS
  perch::twin::DdsTrainOptions dds;  // --source dds: domain, sets, publication, end conditions
  std::string ns_allow;              // --source dds: comma-separated namespaces
};

std::string command_line(const TrainOptions& o) {
  std::ostringstream os;
  os << "perch train";
  if (!o.resume.empty()) {
    os << " --resume " << o.resume;
  } else {
    os << " --config " << o.config << " --out " << o.out;
  }
  if (o.seed >= 0) os << " --seed " << o.seed;
  if (o.updates >= 0) os << " --updates " << o.updates;
  if (o.env_steps >= 0) os << " --env-steps " << o.env_steps;
  if (o.threads > 0) os << " --threads " << o.threads;
  return os.str();
}

// The run directory: a resumed one (its config, with --updates/--threads applied) or a new one.
std::unique_ptr<RunDirectory> open_run(const TrainOptions& o, TrainingConfig& config) {
  std::unique_ptr<RunDirectory> run;
  if (!o.resume.empty()) {
    if (perch::twin::is_dds_run_directory(o.resume)) {
      throw std::runtime_error("perch train: --resume " + o.resume +
                               " is a run of the DDS trainer: resume it with --source dds");
    }
    run = std::make_unique<RunDirectory>(RunDirectory::open(o.resume, command_line(o)));
    config = run->config();
  } else {
    config = load_training_config(o.config);
    if (o.seed >= 0) config.seed = static_cast<std::uint64_t>(o.seed);
  }
  if (o.updates >= 0) config.schedule.updates = o.updates;
  if (o.env_steps >= 0) {
    if (config.algo != "ppo") throw std::runtime_error("perch train: --env-steps is PPO's budget; TD3 takes --updates");
    config.ppo.env_steps = o.env_steps;
  }
  if (o.threads > 0) config.schedule.threads = o.threads;
  if (!run) {
    const std::string out = o.out.empty() ? "runs/seed" + std::to_string(config.seed) : o.out;
    run = std::make_unique<RunDirectory>(RunDirectory::create(out, config, metric_columns(config), command_line(o)));
  }
  return run;
}

// The first columns of a metrics.csv row (metric_columns()), before the evaluation's.
std::vector<double> status_row(const TrainerStatus& s, double wall_s, double ups) {
  return {static_cast<double>(s.updates),
          static_cast<double>(s.env_steps),
          static_cast<double>(s.episodes),
          wall_s,
          ups,
          s.mean_critic_loss,
          s.mean_q,
          s.bc_active_fraction,
          s.parameter_noise_sigma,
          s.recent_goal_rate};
}

void print_progress(const TrainerStatus& s, std::int64_t target, const std::vector<AngleResult>& eval, double ups) {
  const double eta = ups > 0 ? (target - s.updates) / ups : 0.0;
  std::printf(
      "updates %7lld/%lld | env steps %8lld | π/8 goal %3.0f%% landed %3.0f%% | π/4 goal %3.0f%% landed %3.0f%%"
      " | train goal %3.0f%% | Q %.3f | σ %.3f | %.0f upd/s | ETA %.0f s\n",
      static_cast<long long>(s.updates), static_cast<long long>(target), static_cast<long long>(s.env_steps),
      100 * eval[0].goal_reached_rate, 100 * eval[0].landed_rate, 100 * eval[1].goal_reached_rate,
      100 * eval[1].landed_rate, 100 * s.recent_goal_rate, s.mean_q, s.parameter_noise_sigma, ups, eta);
  if (!s.incline_success.empty()) {
    // The success-driven incline curriculum (TaskConfig::incline_bins), low to high incline.
    std::printf("  incline bins, train goal %% / draw %%:");
    for (std::size_t b = 0; b < s.incline_success.size(); ++b) {
      std::printf(" %.0f/%.0f", 100 * s.incline_success[b], 100 * s.incline_probability[b]);
    }
    std::printf("\n");
  }
  std::fflush(stdout);
}

// The progress evaluation of both learners, on a fixed seed: the landing benchmark at π/8 and
// π/4 (columns success, goal reached, landed per angle), or a reference-suite env's return over
// eval_episodes (columns mean, std, goal rate). threads 1: a TD3 rollout thread keeps the other core.
struct ProgressEval {
  std::vector<double> columns;       // eval_columns(config)
  std::vector<AngleResult> landing;  // the landing task's
  ReturnStats returns;               // a reference env's
};

ProgressEval evaluate_progress(const TrainingConfig& config, const reference::EnvFactory& make_env,
                               const ActorSnapshot& actor, std::uint64_t seed) {
  ProgressEval e;
  if (reference::is_reference_env(config)) {
    e.returns = evaluate_returns(make_env, &actor, config.schedule.eval_episodes, seed, 1);
    e.columns = {e.returns.mean, e.returns.std, e.returns.goal_rate};
    return e;
  }
  BenchmarkOptions bo;
  bo.angles_rad = kProgressAngles;
  bo.episodes = config.schedule.eval_episodes;
  bo.seed = seed;
  bo.threads = 1;
  e.landing = run_benchmark(config.task, &actor, bo);
  for (const AngleResult& a : e.landing) {
    for (double v : {a.success_rate, a.goal_reached_rate, a.landed_rate}) e.columns.push_back(v);
  }
  return e;
}

// TD3's progress line for a reference-suite env: its return (its goal rate for the sparse lunar-goal).
void print_reference_progress(const TrainerStatus& s, const ReturnStats& r, const TrainingConfig& config, double ups) {
  const double eta = ups > 0 ? (config.schedule.updates - s.updates) / ups : 0.0;
  char judged[96];
  if (r.own_reward) {
    std::snprintf(judged, sizeof judged, "return %8.1f ± %6.1f (train %8.1f)", r.mean, r.std, s.recent_return);
  } else {
    std::snprintf(judged, sizeof judged, "goal %3.0f%% (train %3.0f%%)", 100 * r.goal_rate, 100 * s.recent_goal_rate);
  }
  std::printf("updates %7lld/%lld | env steps %8lld | %s %s | Q %.3f | %.0f upd/s | ETA %.0f s\n",
              static_cast<long long>(s.updates), static_cast<long long>(config.schedule.updates),
              static_cast<long long>(s.env_steps), config.env.c_str(), judged, s.mean_q, ups, eta);
  std::fflush(stdout);
}

// The counters an in-process run checkpoints (no DDS fields).
CheckpointState checkpoint_of(const TrainerStatus& s, const perch::training::Td3& td3, double wall_s) {
  CheckpointState c;
  c.actor_average_steps = td3.actor_average_steps();
  c.updates = s.updates;
  c.env_steps = s.env_steps;
  c.parameter_noise_sigma = s.parameter_noise_sigma;
  c.wall_s = wall_s;
  return c;
}

int run_train(const TrainOptions& o) {
  TrainingConfig config;
  const std::unique_ptr<RunDirectory> run = open_run(o, config);
  if (config.algo != "td3") throw std::runtime_error("perch train: --resume is for TD3 runs, " + o.resume + " is PPO");
  const reference::EnvFactory make_env = reference::env_factory(config);
  Trainer trainer(config, make_env);
  const std::int64_t demo = trainer.collect_demonstrations();
  CheckpointState state;
  fs::path ckpt;
  if (!o.resume.empty() && run->latest_checkpoint(ckpt, state)) {
    trainer.td3().load(ckpt);
    trainer.td3().set_actor_average_steps(state.actor_average_steps);
    trainer.restore(state.updates, state.env_steps, state.parameter_noise_sigma);
    std::printf("resumed %s at %lld updates\n", ckpt.string().c_str(), static_cast<long long>(state.updates));
  }
  std::printf("perch train: run %s, seed %llu, %lld Q updates, %lld demo transitions, %d thread(s)\n",
              run->path().string().c_str(), static_cast<unsigned long long>(config.seed),
              static_cast<long long>(config.schedule.updates), static_cast<long long>(demo), config.schedule.threads);
  std::fflush(stdout);

  g_stop = false;
  std::signal(SIGINT, on_sigint);
  const auto t0 = std::chrono::steady_clock::now();
  const double wall0 = state.wall_s;
  const std::int64_t updates0 = trainer.status().updates;
  const auto wall = [&] {
    return wall0 + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  std::int64_t last_ckpt = updates0;
  const auto every = [&](const TrainerStatus& s) {
    const double elapsed = wall();
    const double ups = (s.updates - updates0) / std::max(1e-9, elapsed - wall0);
    std::vector<double> row = status_row(s, elapsed, ups);
    const ProgressEval eval =
        evaluate_progress(config, make_env, trainer.snapshot(), 7000000 + static_cast<std::uint64_t>(s.updates));
    const bool reference_env = reference::is_reference_env(config);
    if (reference_env) row.push_back(s.recent_return);  // train_return, before the evaluation's columns
    row.insert(row.end(), eval.columns.begin(), eval.columns.end());
    run->append_metrics(row);
    if (!o.quiet && reference_env) print_reference_progress(s, eval.returns, config, ups);
    if (!o.quiet && !reference_env) print_progress(s, config.schedule.updates, eval.landing, ups);
    if (s.updates - last_ckpt >= config.schedule.checkpoint_every_updates) {
      run->save_checkpoint(trainer.td3(), checkpoint_of(s, trainer.td3(), elapsed));
      last_ckpt = s.updates;
    }
  };
  trainer.run(config.schedule.updates, &g_stop, config.schedule.eval_every_updates, every);
  std::signal(SIGINT, SIG_DFL);

  const TrainerStatus& s = trainer.status();
  const CheckpointState final_state = checkpoint_of(s, trainer.td3(), wall());
  run->save_checkpoint(trainer.td3(), final_state);
  run->save_final(trainer.td3(), final_state);
  std::printf("%s after %lld updates in %.1f s (%.1f updates/s); weights: %s\n", g_stop ? "interrupted" : "done",
              static_cast<long long>(s.updates), final_state.wall_s - wall0,
              (s.updates - updates0) / std::max(1e-9, final_state.wall_s - wall0),
              (run->path() / "final" / "actor.pnw").string().c_str());
  return g_stop ? 130 : 0;
}

// PPO's progress text: the deterministic policy's return, or its success at π/8 and π/4.
std::string ppo_progress_text(const ProgressEval& e) {
  char buf[160];
  if (e.landing.empty()) {
    std::snprintf(buf, sizeof buf, "eval return %8.1f ± %6.1f", e.returns.mean, e.returns.std);
  } else {
    std::snprintf(buf, sizeof buf, "π/8 success %3.0f%% | π/4 success %3.0f%%", 100 * e.landing[0].success_rate,
                  100 * e.landing[1].success_rate);
  }
  return buf;
}

// `algo = "ppo"`: the on-policy baseline (training/ppo_trainer.h). No resume: a PPO run is short.
int run_ppo_train(const TrainOptions& o) {
  if (!o.resume.empty()) throw std::runtime_error("perch train: --resume is for TD3 runs; a PPO run starts afresh");
  TrainingConfig config;
  const std::unique_ptr<RunDirectory> run = open_run(o, config);
  const reference::EnvFactory make_env = reference::env_factory(config);
  PpoTrainer trainer(config, make_env);
  std::printf("perch train: PPO on %s, run %s, seed %llu, %lld env steps (%d envs × %d steps per rollout)\n",
              config.env.c_str(), run->path().string().c_str(), static_cast<unsigned long long>(config.seed),
              static_cast<long long>(config.ppo.env_steps), config.ppo.envs, config.ppo.steps_per_env);
  std::fflush(stdout);
  g_stop = false;
  std::signal(SIGINT, on_sigint);
  const auto t0 = std::chrono::steady_clock::now();
  const auto wall = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  const auto every = [&](const PpoStatus& s) {
    const double elapsed = wall(), sps = s.env_steps / std::max(1e-9, elapsed);
    const ProgressEval eval =
        evaluate_progress(config, make_env, trainer.snapshot(), 7000000 + static_cast<std::uint64_t>(s.env_steps));
    const std::string text = ppo_progress_text(eval);
    std::vector<double> row = {static_cast<double>(s.gradient_steps),
                               static_cast<double>(s.env_steps),
                               static_cast<double>(s.episodes),
                               elapsed,
                               sps,
                               s.last.policy_loss,
                               s.last.value_loss,
                               s.last.entropy,
                               s.last.approx_kl,
                               s.last.clip_fraction,
                               s.last.std,
                               s.recent_return,
                               s.recent_goal_rate};
    row.insert(row.end(), eval.columns.begin(), eval.columns.end());
    run->append_metrics(row);
    if (!o.quiet) {
      const double eta = (config.ppo.env_steps - s.env_steps) / std::max(1e-9, sps);
      std::printf(
          "env steps %8lld/%lld | %s | train return %8.1f goal %3.0f%% | σ %.3f | KL %.4f | %.0f steps/s | "
          "ETA %.0f s\n",
          static_cast<long long>(s.env_steps), static_cast<long long>(config.ppo.env_steps), text.c_str(),
          s.recent_return, 100 * s.recent_goal_rate, s.last.std, s.last.approx_kl, sps, eta);
      std::fflush(stdout);
    }
  };
  trainer.run(&g_stop, every);
  std::signal(SIGINT, SIG_DFL);
  trainer.ppo().save(run->path() / "final");
  std::printf("%s after %lld env steps in %.1f s; weights: %s\n", g_stop ? "interrupted" : "done",
              static_cast<long long>(trainer.status().env_steps), wall(),
              (run->path() / "final" / "actor.pnw").string().c_str());
  return g_stop ? 130 : 0;
}

// `--source dds`: the trainer fed by twin sets over DDS (twin/trainer/dds_train.h).
int run_dds(const TrainOptions& o) {
  perch::twin::DdsTrainOptions d = o.dds;
  d.resume = o.resume;
  const fs::path config_file = o.resume.empty() ? fs::path(o.config) : fs::path(o.resume) / "config.toml";
  d.config = load_training_config(config_file);
  if (d.config.algo != "td3") {
    throw std::runtime_error("perch train --source dds: TD3 only, " + config_file.string() + " is PPO");
  }
  if (o.updates >= 0) d.config.schedule.updates = o.updates;
  if (o.seed >= 0) d.config.seed = static_cast<std::uint64_t>(o.seed);
  std::stringstream ss(o.ns_allow);
  for (std::string ns; std::getline(ss, ns, ',');) {
    if (!ns.empty()) d.ns_allow.insert(ns);
  }
  d.out = o.out;
  d.quiet = o.quiet;
  d.command =
      "perch train --source dds " +
      (o.resume.empty() ? "--config " + o.config + (o.out.empty() ? "" : " --out " + o.out) : "--resume " + o.resume);
  d.validate();
  perch::twin::ShutdownSignal shutdown;
  return perch::twin::run_dds_trainer(d, shutdown);
}

}  // namespace

namespace perch::twin {

CommandRun train_command(CLI::App& sub) {
  auto o = std::make_shared<TrainOptions>();
  sub.add_option("--config", o->config, "training config TOML (training/configs/*.toml)")->check(CLI::ExistingFile);
  sub.add_option("--seed", o->seed, "seed (overrides the config's)")->check(CLI::NonNegativeNumber);
  sub.add_option("--updates", o->updates, "Q-function updates (overrides schedule.updates)")
      ->check(CLI::NonNegativeNumber);
  sub.add_option("--env-steps", o->env_steps,
                 "policy steps, PPO's budget (overrides ppo.env_steps; algo = \"ppo\" only)")
      ->check(CLI::PositiveNumber);
  sub.add_option("--out", o->out, "new run directory (default runs/seed<S>; --source dds: none unless given)");
  sub.add_flag("--quiet", o->quiet, "no progress lines");
  sub.add_option("--source", o->source,
                 "where episodes come from: local (in-process rollouts) or dds (twin sets streaming over DDS, "
                 "twin/trainer/dds_train.h; the actor is published on rt/perch/policy_weights)")
      ->check(CLI::IsMember({"local", "dds"}))
      ->capture_default_str();
  sub.add_option("--resume", o->resume,
                 "resume the run in this directory from its latest checkpoint (--source dds: also the weights "
                 "version and the episodes already learned from)")
      ->check(CLI::ExistingDirectory);
  CLI::Option_group* local = sub.add_option_group("--source local");
  local->add_option("--threads", o->threads, "1: sequential, reproducible; 2: rollouts overlapped with updates")
      ->check(CLI::Range(1, 2));
  CLI::Option_group* dds = sub.add_option_group("--source dds");
  dds->add_option("--domain", o->dds.domain_id, "DDS domain id, 0..232")->capture_default_str();
  add_dds_options(*dds);
  dds->add_option("--ns-allow", o->ns_allow, "comma-separated twin-set namespaces to accept (default: every set)");
  dds->add_option("--publish-every", o->dds.publish_every_updates,
                  "publish the actor every K updates (and whenever the trainer asks its sets for data after updating)")
      ->capture_default_str();
  dds->add_option("--episodes", o->dds.max_episodes, "stop after this many accepted episodes (0: no limit)")
      ->capture_default_str();
  dds->add_option("--idle-timeout", o->dds.idle_timeout_s, "stop when no episode arrived for this long, s (0: never)")
      ->capture_default_str();
  sub.get_option("--resume")->excludes(sub.get_option("--config"));
  sub.get_option("--resume")->excludes(sub.get_option("--seed"));
  sub.get_option("--resume")->excludes(sub.get_option("--out"));
  sub.footer("Exit codes: 0 done, 130 interrupted (a checkpoint and the final weights are still written).");
  return [o, local, dds] {
    const CLI::Option_group* unused = o->source == "dds" ? local : dds;
    for (const CLI::Option* opt : unused->get_options()) {
      if (opt->count() > 0) {
        throw std::invalid_argument(opt->get_name() + " does not apply with --source " + o->source);
      }
    }
    if (o->source == "dds") return run_dds(*o);
    // The learner is the config's (a resumed run's config is read by run_train).
    const bool ppo = o->resume.empty() && load_training_config(o->config).algo == "ppo";
    return ppo ? run_ppo_train(*o) : run_train(*o);
  };
}

}  // namespace perch::twin
