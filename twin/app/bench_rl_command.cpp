// `perch bench-rl`: the RL reference suite (docs/rl-reference.md). Trains a reference config
// (training/configs/reference/*.toml) on several seeds, each a `perch train` child process with
// its own run directory, --jobs at a time; then evaluates every final actor exactly as `perch
// eval` does (the deterministic actor's return over --episodes fixed seeds) and prints the table:
// each seed's mean return, then the mean ± std over seeds, with the wall time of each run.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <thread>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "policy/weight_file.h"
#include "training/reference/reference_envs.h"
#include "training/return_evaluation.h"
#include "training/training_config.h"
#include "twin/app/child_process.h"
#include "twin/app/command.h"

namespace {

namespace fs = std::filesystem;
using namespace perch::training;

struct BenchRlOptions {
  std::string config;
  std::string seeds = "1,2,3,4,5";
  std::string out;
  int episodes = 100;
  std::int64_t eval_seed = 20260101;
  int jobs = 2;
  std::int64_t updates = -1;
  std::int64_t env_steps = -1;
  bool eval_only = false;
};

// "1,2,5" or "1-5" or a mix.
std::vector<std::uint64_t> parse_seeds(const std::string& text) {
  std::vector<std::uint64_t> seeds;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) {
    const auto dash = item.find('-');
    try {
      std::size_t used = 0;
      if (dash == std::string::npos) {
        seeds.push_back(std::stoull(item, &used));
        if (used != item.size()) throw std::invalid_argument(item);
      } else {
        const std::uint64_t a = std::stoull(item.substr(0, dash)), b = std::stoull(item.substr(dash + 1));
        if (b < a || b - a > 1000) throw std::invalid_argument(item);
        for (std::uint64_t s = a; s <= b; ++s) seeds.push_back(s);
      }
    } catch (const std::exception&) {
      throw std::runtime_error("--seeds: \"" + item + "\" is not a seed or a range a-b (comma-separated list)");
    }
  }
  if (seeds.empty()) throw std::runtime_error("--seeds: empty list");
  return seeds;
}

struct SeedRun {
  std::uint64_t seed = 0;
  fs::path dir;
  double wall_s = 0.0;
  ReturnStats eval;
};

// Trains every seed, `jobs` child processes at a time; throws naming a seed whose run failed.
void train_seeds(const BenchRlOptions& o, std::vector<SeedRun>& runs) {
  struct Running {
    SeedRun* run;
    std::unique_ptr<perch::twin::ChildProcess> child;
    std::chrono::steady_clock::time_point t0;
    std::string output;
  };
  std::deque<SeedRun*> queue;
  for (SeedRun& r : runs) queue.push_back(&r);
  std::vector<Running> running;
  const std::string self = perch::twin::self_executable();
  while (!queue.empty() || !running.empty()) {
    while (!queue.empty() && static_cast<int>(running.size()) < o.jobs) {
      SeedRun* r = queue.front();
      queue.pop_front();
      std::vector<std::string> argv = {
          self,    "train",         "--config",  o.config, "--seed", std::to_string(r->seed),
          "--out", r->dir.string(), "--threads", "1",      "--quiet"};
      if (o.updates >= 0) argv.insert(argv.end(), {"--updates", std::to_string(o.updates)});
      if (o.env_steps >= 0) argv.insert(argv.end(), {"--env-steps", std::to_string(o.env_steps)});
      std::printf("seed %llu: training into %s\n", static_cast<unsigned long long>(r->seed), r->dir.string().c_str());
      std::fflush(stdout);
      running.push_back({r, std::make_unique<perch::twin::ChildProcess>(argv), std::chrono::steady_clock::now(), {}});
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    for (auto it = running.begin(); it != running.end();) {
      it->child->read_output(it->output);
      const std::optional<int> code = it->child->poll();
      if (!code) {
        ++it;
        continue;
      }
      it->output += it->child->drain_output();
      it->run->wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - it->t0).count();
      if (*code != 0) {
        throw std::runtime_error("perch bench-rl: seed " + std::to_string(it->run->seed) + " failed with exit code " +
                                 std::to_string(*code) + ":\n" + it->output);
      }
      std::printf("seed %llu: trained in %.0f s\n", static_cast<unsigned long long>(it->run->seed), it->run->wall_s);
      std::fflush(stdout);
      it = running.erase(it);
    }
  }
}

// Mean and (population) std of values over seeds.
std::pair<double, double> mean_std(const std::vector<double>& v) {
  double mean = 0.0, sq = 0.0;
  for (double x : v) {
    mean += x / static_cast<double>(v.size());
    sq += x * x / static_cast<double>(v.size());
  }
  return {mean, std::sqrt(std::max(0.0, sq - mean * mean))};
}

// One seed's progress column by q_updates (or env_steps for PPO) from its metrics.csv.
std::map<double, double> metrics_column(const fs::path& run, const std::string& x, const std::string& y) {
  std::ifstream in(run / "metrics.csv");
  std::string line;
  std::map<double, double> out;
  if (!std::getline(in, line)) return out;
  std::vector<std::string> header;
  std::stringstream hs(line);
  for (std::string cell; std::getline(hs, cell, ',');) header.push_back(cell);
  const auto at = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const std::size_t xi = at(x), yi = at(y);
  if (xi == header.size() || yi == header.size()) return out;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ls(line);
    for (std::string cell; std::getline(ls, cell, ',');) cells.push_back(cell);
    if (cells.size() == header.size()) out[std::stod(cells[xi])] = std::stod(cells[yi]);
  }
  return out;
}

// The learning curve over seeds: mean ± std of the progress evaluations at each x all seeds share.
nlohmann::json learning_curve(const std::vector<SeedRun>& runs, const std::string& x, const std::string& y) {
  std::vector<std::map<double, double>> columns;
  for (const SeedRun& r : runs) columns.push_back(metrics_column(r.dir, x, y));
  nlohmann::json curve = nlohmann::json::array();
  if (columns.empty()) return curve;
  std::printf("\nlearning curve, %s over %zu seeds (progress evaluations)\n%12s %10s %10s\n", y.c_str(), runs.size(),
              x.c_str(), "mean", "std");
  for (const auto& [at, unused] : columns[0]) {
    std::vector<double> values;
    for (const auto& c : columns) {
      const auto it = c.find(at);
      if (it != c.end()) values.push_back(it->second);
    }
    if (values.size() != columns.size()) continue;
    const auto [mean, std] = mean_std(values);
    std::printf("%12.0f %10.3f %10.3f\n", at, mean, std);
    curve.push_back({{x, at}, {"mean", mean}, {"std", std}});
  }
  return curve;
}

// An actor weights file flown deterministically on the evaluation episodes (--episodes from --eval-seed).
ReturnStats evaluate_weights(const BenchRlOptions& o, const TrainingConfig& config, const fs::path& weights) {
  ActorSnapshot actor;
  actor.params = perch::policy::read_weights(weights, actor.spec);
  return evaluate_returns(reference::env_factory(config), &actor, o.episodes, static_cast<std::uint64_t>(o.eval_seed),
                          2);
}

// Where the runs kept an average of the actor's weights (td3.average_actor_last), the same
// episodes flown by it: a second table, the final actor's above stays the benchmark's.
void evaluate_actor_averages(const BenchRlOptions& o, const TrainingConfig& config, const std::vector<SeedRun>& runs,
                             nlohmann::json& summary) {
  std::vector<double> returns;
  for (const SeedRun& r : runs) {
    if (!fs::exists(r.dir / "final" / "actor_average.pnw")) return;
  }
  std::printf("\nthe average of the actor's weights (final/actor_average.pnw), the same episodes\n%-8s %12s %10s\n",
              "seed", "return", "± (eps)");
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const ReturnStats e = evaluate_weights(o, config, runs[i].dir / "final" / "actor_average.pnw");
    std::printf("%-8llu %12.1f %10.1f\n", static_cast<unsigned long long>(runs[i].seed), e.mean, e.std);
    summary["seeds"][i]["average_return_mean"] = e.mean;
    summary["seeds"][i]["average_return_std"] = e.std;
    returns.push_back(e.mean);
  }
  const auto [mean, std] = mean_std(returns);
  std::printf("%-8s %12.1f %10.1f   (mean ± std over %zu seeds)\n", "all", mean, std, runs.size());
  summary["average_return_mean_over_seeds"] = mean;
  summary["average_return_std_over_seeds"] = std;
}

int run_bench_rl(const BenchRlOptions& o) {
  const TrainingConfig config = load_training_config(o.config);
  if (!reference::is_reference_env(config)) {
    throw std::runtime_error("perch bench-rl: " + o.config + " trains env \"" + config.env +
                             "\"; the landing task is benchmarked by perch eval");
  }
  const fs::path out =
      o.out.empty() ? fs::path("runs") / ("bench-" + fs::path(o.config).stem().string()) : fs::path(o.out);
  std::vector<SeedRun> runs;
  for (std::uint64_t s : parse_seeds(o.seeds)) runs.push_back({s, out / ("seed" + std::to_string(s)), 0.0, {}});
  if (!o.eval_only) train_seeds(o, runs);
  std::printf("\n%s (%s, %s), %d evaluation episodes from seed %lld\n%-8s %12s %10s %8s %10s\n", o.config.c_str(),
              config.env.c_str(), config.algo.c_str(), o.episodes, static_cast<long long>(o.eval_seed), "seed",
              "return", "± (eps)", "goal", "train s");
  nlohmann::json summary = {{"config", o.config},     {"env", config.env},        {"algo", config.algo},
                            {"episodes", o.episodes}, {"eval_seed", o.eval_seed}, {"seeds", nlohmann::json::array()}};
  std::vector<double> returns, goal_rates;
  for (SeedRun& r : runs) {
    const fs::path weights = r.dir / "final" / "actor.pnw";
    r.eval = evaluate_weights(o, config, weights);
    std::printf("%-8llu %12.1f %10.1f %7.0f%% %10.0f\n", static_cast<unsigned long long>(r.seed), r.eval.mean,
                r.eval.std, 100 * r.eval.goal_rate, r.wall_s);
    returns.push_back(r.eval.mean);
    goal_rates.push_back(r.eval.goal_rate);
    summary["seeds"].push_back({{"seed", r.seed},
                                {"return_mean", r.eval.mean},
                                {"return_std", r.eval.std},
                                {"goal_rate", r.eval.goal_rate},
                                {"train_wall_s", r.wall_s},
                                {"weights", weights.string()}});
  }
  const auto [mean, std] = mean_std(returns);
  const auto [goal_mean, goal_std] = mean_std(goal_rates);
  std::printf("%-8s %12.1f %10.1f   (mean ± std over %zu seeds; goal rate %.1f ± %.1f %%)\n", "all", mean, std,
              runs.size(), 100 * goal_mean, 100 * goal_std);
  summary["return_mean_over_seeds"] = mean;
  summary["return_std_over_seeds"] = std;
  summary["goal_rate_mean_over_seeds"] = goal_mean;
  summary["goal_rate_std_over_seeds"] = goal_std;
  evaluate_actor_averages(o, config, runs, summary);
  const std::string x = config.algo == "ppo" ? "env_steps" : "q_updates";
  // A sparse goal task (no reward of its own): the curve is the goal rate.
  summary["curve_y"] = !runs.front().eval.own_reward ? "eval_goal_rate" : "eval_return_mean";
  summary["curve"] = learning_curve(runs, x, summary["curve_y"]);
  fs::create_directories(out);
  std::ofstream(out / "summary.json") << summary.dump(2) << "\n";
  std::printf("summary: %s\n", (out / "summary.json").string().c_str());
  return 0;
}

}  // namespace

namespace perch::twin {

CommandRun bench_rl_command(CLI::App& sub) {
  auto o = std::make_shared<BenchRlOptions>();
  sub.add_option("--config", o->config, "reference-suite training config (training/configs/reference/*.toml)")
      ->required()
      ->check(CLI::ExistingFile);
  sub.add_option("--seeds", o->seeds, "training seeds: a comma-separated list and/or ranges a-b")
      ->capture_default_str();
  sub.add_option("--out", o->out, "folder of the runs, OUT/seed<S> each (default runs/bench-<config name>)");
  sub.add_option("--episodes", o->episodes, "evaluation episodes per seed")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  sub.add_option("--eval-seed", o->eval_seed, "first evaluation seed (episode i: eval-seed + i)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub.add_option("--jobs", o->jobs, "training runs at once (one core each)")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  sub.add_option("--updates", o->updates, "Q-function updates per run (overrides the config's)")
      ->check(CLI::NonNegativeNumber);
  sub.add_option("--env-steps", o->env_steps, "policy steps per run, PPO configs (overrides ppo.env_steps)")
      ->check(CLI::PositiveNumber);
  sub.add_flag("--eval-only", o->eval_only, "evaluate the runs already in --out, train nothing");
  sub.footer("Exit codes: 0 done, 1 a run failed or bad input. Writes OUT/summary.json.");
  return [o] { return run_bench_rl(*o); };
}

}  // namespace perch::twin
