// `perch eval`: the landing benchmark (design.md §8) on an actor weights file, or on the task's
// demonstrator (`--demonstrator`), the baseline the policy learns from. For a reference-suite
// env (the config's `env`: pendulum, lunar, lunar-goal) it is the mean return (or goal rate) instead
// (docs/rl-reference.md).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <CLI/CLI.hpp>

#include "policy/weight_file.h"
#include "training/landing_benchmark.h"
#include "training/landing_task.h"
#include "training/reference/reference_envs.h"
#include "training/return_evaluation.h"
#include "twin/app/command.h"

namespace {

namespace fs = std::filesystem;
using namespace perch::training;

struct EvalOptions {
  std::string weights;
  std::string config;
  int episodes = 100;
  std::string angles;
  std::int64_t seed = 20260101;
  bool json = false;
  bool demonstrator = false;
  bool randomize = false;
  bool nominal = false;
  int threads = 2;
  std::string episodes_csv;
};

// --episodes-csv: the rows, or an error naming the file.
void write_episodes_csv(const std::string& path, const std::string& rows) {
  std::ofstream out(path);
  out << rows;
  if (!out) throw std::runtime_error("perch eval: cannot write --episodes-csv " + path);
}

// A reference-suite env: the return of `episodes` episodes from seeds seed, seed + 1, …
void run_reference_eval(const EvalOptions& o, const TrainingConfig& config, const ActorSnapshot* actor) {
  if (!o.angles.empty() || o.randomize || o.nominal) {
    throw std::runtime_error("perch eval: --angles, --randomize and --nominal are the landing task's; env \"" +
                             config.env + "\" has none");
  }
  const ReturnStats r = evaluate_returns(perch::training::reference::env_factory(config), actor, o.episodes,
                                         static_cast<std::uint64_t>(o.seed), o.threads);
  if (!o.episodes_csv.empty()) write_episodes_csv(o.episodes_csv, episodes_csv(r));
  const std::string who = actor == nullptr ? "the " + config.env + " demonstrator" : o.weights;
  if (o.json) {
    std::printf(
        "{\"env\": \"%s\", \"episodes\": %d, \"seed\": %lld, \"return_mean\": %.6f, \"return_std\": %.6f, "
        "\"goal_rate\": %.6f, \"mean_length\": %.3f}\n",
        config.env.c_str(), r.episodes, static_cast<long long>(o.seed), r.mean, r.std, r.goal_rate, r.mean_length);
  } else {
    // A sparse goal task (lunar-goal) is judged by its goal rate; the dense ones by their return.
    char judged[96];
    if (!r.own_reward) {
      std::snprintf(judged, sizeof judged, "goal reached %.1f %%", 100 * r.goal_rate);
    } else {
      std::snprintf(judged, sizeof judged, "return %.1f ± %.1f", r.mean, r.std);
    }
    std::printf("%s on %s: %s over %d episodes (seeds %lld–%lld), %.0f steps per episode\n", who.c_str(),
                config.env.c_str(), judged, r.episodes, static_cast<long long>(o.seed),
                static_cast<long long>(o.seed) + r.episodes - 1, r.mean_length);
  }
}

void run_eval(const EvalOptions& o) {
  if (o.weights.empty() == !o.demonstrator) {
    throw std::runtime_error("perch eval: give exactly one of --weights FILE or --demonstrator");
  }
  ActorSnapshot actor;
  if (!o.demonstrator) actor.params = perch::policy::read_weights(o.weights, actor.spec);
  const TrainingConfig trained = o.demonstrator ? (o.config.empty() ? TrainingConfig{} : load_training_config(o.config))
                                                : training_config_for_weights(o.weights, o.config);
  if (perch::training::reference::is_reference_env(trained)) {
    run_reference_eval(o, trained, o.demonstrator ? nullptr : &actor);
    return;
  }
  TaskConfig task = trained.task;
  // The benchmark's tolerances are the contract, whatever the training config tightened.
  task.tolerance = GoalTolerance{};
  if (o.randomize) task.randomize_dynamics = true;
  if (o.nominal) task.randomize_dynamics = false;
  BenchmarkOptions bo;
  if (!o.angles.empty()) bo.angles_rad = perch::twin::parse_angles(o.angles);
  bo.episodes = o.episodes;
  bo.seed = static_cast<std::uint64_t>(o.seed);
  bo.threads = o.threads;
  const std::vector<AngleResult> results = run_benchmark(task, o.demonstrator ? nullptr : &actor, bo);
  if (!o.episodes_csv.empty()) write_episodes_csv(o.episodes_csv, episodes_csv(task, results, bo.seed));
  if (o.json) {
    std::printf("%s\n", to_json(results).c_str());
  } else {
    std::printf("landing benchmark: %s, %d episodes per angle, seed %lld, dynamics %s\n",
                o.demonstrator ? ("the " + task.demonstrator + " demonstrator").c_str() : o.weights.c_str(), o.episodes,
                static_cast<long long>(o.seed), task.randomize_dynamics ? "randomized" : "nominal");
    std::printf("%s", format_table(results).c_str());
  }
}

}  // namespace

namespace perch::twin {

std::vector<double> parse_angles(const std::string& text) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size() || v < 0.0 || v >= M_PI / 2) {
      throw std::runtime_error("--angles: \"" + item + "\" is not an angle in [0, pi/2) rad (comma-separated list)");
    }
    out.push_back(v);
  }
  if (out.empty()) throw std::runtime_error("--angles: empty list");
  return out;
}

CommandRun eval_command(CLI::App& sub) {
  auto o = std::make_shared<EvalOptions>();
  sub.add_option("--weights", o->weights, "actor weights file (e.g. RUN/final/actor.pnw)")->check(CLI::ExistingFile);
  sub.add_flag("--demonstrator", o->demonstrator,
               "fly the task's demonstrator instead of a policy (task from --task-config, else the defaults)");
  sub.add_option(
         "--task-config", o->config,
         "training config TOML of the task (default: NAME.config.toml beside NAME.pnw, or the run's config.toml)")
      ->check(CLI::ExistingFile);
  sub.add_option("--episodes", o->episodes, "episodes per angle")->check(CLI::Range(1, 100000));
  sub.add_option("--angles", o->angles, "comma-separated incline angles, rad (default: 0, π/16, …, π/3)");
  sub.add_option("--seed", o->seed,
                 "first evaluation seed (episode i of angle j: seed + 1000 j + i; a reference-suite env: seed + i)")
      ->check(CLI::NonNegativeNumber);
  sub.add_flag("--json", o->json, "print JSON instead of the table");
  CLI::Option* randomize = sub.add_flag(
      "--randomize", o->randomize,
      "draw the whole μ per episode: dynamics and the observation channel (sensor noise, latency; docs/physics.md)");
  sub.add_flag("--nominal", o->nominal, "nominal μ, even where the task config randomizes (default: the config's)")
      ->excludes(randomize);
  sub.add_option("--threads", o->threads, "threads over episodes")->check(CLI::Range(1, 2));
  sub.add_option("--episodes-csv", o->episodes_csv,
                 "also write one CSV row per episode to this file: the landing task's seed, goal, outcome, touchdown, "
                 "closest approach and μ; a reference-suite env's seed, return, length, end, last reward, goal");
  return [o] {
    run_eval(*o);
    return 0;
  };
}

}  // namespace perch::twin
