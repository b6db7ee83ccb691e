// `perch select`: choose a run's policy among its checkpoints on validation episodes
// (training/checkpoint_selection.h). Every checkpoint's actor, target actor and actor average (where
// the run kept one) and the final actor fly the same episodes from a validation seed range (never the benchmark's); the
// best mean success is copied to RUN/best/actor.pnw, with RUN/best/selection.json saying which and why. `perch eval
// --weights RUN/best/actor.pnw` then reports it on the benchmark seeds.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "training/checkpoint_selection.h"
#include "training/landing_benchmark.h"
#include "training/reference/reference_envs.h"
#include "twin/app/command.h"

namespace {

namespace fs = std::filesystem;
using namespace perch::training;

struct SelectOptions {
  std::string run;
  int episodes = 30;
  std::string angles = "0,0.19635,0.3927,0.589,0.7854";  // 0 … π/4: the angles the issues target
  std::int64_t seed = 90000000;
  std::string dynamics = "config";
  int threads = 2;
  bool dry_run = false;
};

// The dynamics the candidates fly: the run's config's, nominal, randomized, or both of the last two.
std::vector<TaskConfig> selection_tasks(const TaskConfig& trained, const std::string& dynamics) {
  TaskConfig task = trained;
  task.tolerance = GoalTolerance{};  // the contract's, whatever the training tightened (as perch eval)
  TaskConfig nominal = task, randomized = task;
  nominal.randomize_dynamics = false;
  randomized.randomize_dynamics = true;
  if (dynamics == "config") return {task};
  if (dynamics == "nominal") return {nominal};
  if (dynamics == "randomized") return {randomized};
  return {nominal, randomized};  // "both" (CLI::IsMember checked the name)
}

int run_select(const SelectOptions& o) {
  const fs::path run(o.run);
  if (!fs::exists(run / "config.toml")) {
    throw std::runtime_error("perch select: " + o.run + " has no config.toml (not a perch train run folder)");
  }
  const TrainingConfig trained = load_training_config(run / "config.toml");
  if (reference::is_reference_env(trained)) {
    throw std::runtime_error("perch select: the run trained env \"" + trained.env +
                             "\"; selection flies the landing benchmark only");
  }
  std::vector<SelectionCandidate> candidates = selection_candidates(run);
  BenchmarkOptions bo;
  bo.angles_rad = perch::twin::parse_angles(o.angles);
  bo.episodes = o.episodes;
  bo.seed = static_cast<std::uint64_t>(o.seed);
  bo.threads = o.threads;
  const std::vector<TaskConfig> tasks = selection_tasks(trained.task, o.dynamics);
  std::printf("perch select: %zu candidates of %s, %d episodes per angle at %zu angles, seed %lld, dynamics %s\n",
              candidates.size(), o.run.c_str(), o.episodes, bo.angles_rad.size(), static_cast<long long>(o.seed),
              o.dynamics.c_str());
  std::fflush(stdout);
  evaluate_candidates(tasks, bo, candidates);
  const std::size_t best = best_candidate(candidates);
  std::printf("%-22s %8s  %s\n", "candidate", "mean %", "success % per angle (per dynamics, in order)");
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    std::string per;
    for (double v : candidates[i].success) per += (per.empty() ? "" : " ") + std::to_string(std::lround(100 * v));
    std::printf("%-22s %8.1f  %s%s\n", candidates[i].name.c_str(), 100 * candidates[i].mean_success, per.c_str(),
                i == best ? "   <- best" : "");
  }
  if (o.dry_run) return 0;
  const fs::path out = run / "best";
  fs::create_directories(out);
  fs::copy_file(candidates[best].path, out / "actor.pnw", fs::copy_options::overwrite_existing);
  nlohmann::json j;
  j["chosen"] = candidates[best].name;
  j["updates"] = candidates[best].updates;
  j["rule"] = "highest mean validation success, the later candidate on a tie";
  j["seed"] = o.seed;
  j["episodes"] = o.episodes;
  j["angles_rad"] = bo.angles_rad;
  j["dynamics"] = o.dynamics;
  nlohmann::json all = nlohmann::json::array();
  for (const SelectionCandidate& c : candidates) {
    all.push_back({{"name", c.name}, {"updates", c.updates}, {"mean_success", c.mean_success}, {"success", c.success}});
  }
  j["candidates"] = all;
  std::ofstream(out / "selection.json") << j.dump(2) << "\n";
  std::printf("chose %s (%.1f %%): %s\n", candidates[best].name.c_str(), 100 * candidates[best].mean_success,
              (out / "actor.pnw").string().c_str());
  return 0;
}

}  // namespace

namespace perch::twin {

CommandRun select_command(CLI::App& sub) {
  auto o = std::make_shared<SelectOptions>();
  sub.add_option("--run", o->run, "run folder of perch train (RUN/checkpoints/u<N>/, RUN/final/)")
      ->required()
      ->check(CLI::ExistingDirectory);
  sub.add_option("--episodes", o->episodes, "validation episodes per angle and dynamics")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  sub.add_option("--angles", o->angles, "comma-separated incline angles, rad")->capture_default_str();
  sub.add_option("--seed", o->seed,
                 "first validation seed (episode i of angle j: seed + 1000 j + i); a range meeting the benchmark's "
                 "seeds is refused")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  sub.add_option("--dynamics", o->dynamics,
                 "what the candidates fly: the run config's dynamics, nominal, randomized (the whole μ), or both "
                 "(their mean)")
      ->capture_default_str()
      ->check(CLI::IsMember({"config", "nominal", "randomized", "both"}));
  sub.add_option("--threads", o->threads, "threads over episodes")->capture_default_str()->check(CLI::Range(1, 2));
  sub.add_flag("--dry-run", o->dry_run, "print the table only; write nothing");
  sub.footer(
      "Candidates: every checkpoint's actor, Polyak-averaged target actor and actor average (td3.average_actor_last, "
      "where the run kept one), and the final actor. The best is "
      "copied to RUN/best/actor.pnw (its config: RUN/config.toml), the table to RUN/best/selection.json. Then "
      "report it with perch eval --weights RUN/best/actor.pnw on the benchmark's seeds.");
  return [o] { return run_select(*o); };
}

}  // namespace perch::twin
