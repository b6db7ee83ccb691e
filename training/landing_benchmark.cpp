#include "training/landing_benchmark.h"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "training/landing_rules.h"
#include "training/landing_task.h"

namespace perch::training {
namespace {

constexpr int kOutcomes = static_cast<int>(physics::Outcome::kTimeout) + 1;

// One benchmark episode flown by `act` (the actor or the demonstrator).
template <typename ActFn>
BenchmarkEpisode fly_benchmark_episode(LandingTask& task, const TaskConfig& config, std::mt19937_64& rng,
                                       const EpisodeStart& start, ActFn&& act, const BenchmarkObserver& observer) {
  task.reset(start);
  if (observer) observer(task);
  BenchmarkEpisode r;
  r.closest_parts = goal_part_ratios(task.achieved_goal(), start.goal, config.tolerance);
  Eigen::VectorXd obs(task.spec().obs_dim);
  for (int t = 0; t < task.max_steps(); ++t) {
    task.spec().observe(task.observed_features(), start.goal, obs);  // through μ's observation channel
    const StepStatus status = task.step(act(start.goal, obs, rng));
    if (observer) observer(task);
    // The goal counts only while flying (before the first contact).
    if (!task.camera_touched() && !task.twin().judge().touched_down) {
      const Eigen::Vector4d parts = goal_part_ratios(task.achieved_goal(), start.goal, config.tolerance);
      if (parts.maxCoeff() < r.min_ratio()) r.closest_parts = parts;
      if (sparse_reward(task.achieved_goal(), start.goal, config.tolerance) > 0.5) r.goal_reached = true;
    }
    if (status == StepStatus::kTerminal) break;
  }
  r.report = task.twin().judge();
  return r;
}

}  // namespace

BenchmarkEpisode run_benchmark_episode(LandingTask& task, const TaskConfig& config, const ActorSnapshot& actor,
                                       double angle, std::uint64_t seed, const BenchmarkObserver& observer) {
  std::mt19937_64 rng(seed);
  const EpisodeStart start = task.sample_start(rng, angle);
  ActorRunner runner(actor, ExplorationNoise{}, rng);
  return fly_benchmark_episode(
      task, config, rng, start,
      [&](const Eigen::VectorXd& goal, const Eigen::VectorXd& obs, std::mt19937_64& g) {
        return runner.act(goal, obs, g);
      },
      observer);
}

BenchmarkEpisode run_demonstrator_episode(LandingTask& task, const TaskConfig& config, double angle, std::uint64_t seed,
                                          const BenchmarkObserver& observer) {
  std::mt19937_64 rng(seed);
  const EpisodeStart start = task.sample_start(rng, angle);
  return fly_benchmark_episode(
      task, config, rng, start,
      [&](const Eigen::VectorXd&, const Eigen::VectorXd&, std::mt19937_64&) { return task.demonstrator_action(); },
      observer);
}

TaskConfig task_config_for_weights(const std::filesystem::path& weights, const std::filesystem::path& config_override) {
  return training_config_for_weights(weights, config_override).task;
}

std::vector<AngleResult> run_benchmark(const TaskConfig& task, const ActorSnapshot* actor,
                                       const BenchmarkOptions& options) {
  const std::vector<double> angles = options.angles_rad.empty() ? benchmark_angles() : options.angles_rad;
  const int threads = std::max(1, std::min(options.threads, 2));
  std::vector<AngleResult> results;
  for (std::size_t j = 0; j < angles.size(); ++j) {
    std::vector<BenchmarkEpisode> episodes(static_cast<std::size_t>(options.episodes));
    // Episodes are independent (own seed, own twin per thread): split them over the threads.
    const auto work = [&](int part) {
      LandingTask env(task, LandingTask::Mode::kBenchmark);
      for (int i = part; i < options.episodes; i += threads) {
        const std::uint64_t seed = options.seed + 1000 * j + static_cast<std::uint64_t>(i);
        episodes[static_cast<std::size_t>(i)] = actor != nullptr
                                                    ? run_benchmark_episode(env, task, *actor, angles[j], seed)
                                                    : run_demonstrator_episode(env, task, angles[j], seed);
      }
    };
    std::vector<std::thread> pool;
    for (int p = 1; p < threads; ++p) pool.emplace_back(work, p);
    work(0);
    for (std::thread& t : pool) t.join();

    AngleResult a;
    a.angle_rad = angles[j];
    a.episodes = options.episodes;
    a.outcome_counts.assign(kOutcomes, 0);
    int reached = 0, landed = 0, both = 0;
    double speed = 0.0, tilt = 0.0, ratio = 0.0;
    for (const BenchmarkEpisode& e : episodes) {
      const bool is_landed = e.report.outcome == physics::Outcome::kLanded;
      reached += e.goal_reached;
      landed += is_landed;
      both += e.goal_reached && is_landed;
      ratio += e.min_ratio();
      a.closest_approach += e.closest_parts;
      a.outcome_counts[static_cast<int>(e.report.outcome)] += 1;
      if (e.report.touched_down) {
        a.touchdowns += 1;
        speed += e.report.touchdown_speed_mps;
        tilt += e.report.tilt_error_rad;
      }
    }
    a.per_episode = episodes;
    const double n = std::max(1, options.episodes);
    a.goal_reached_rate = reached / n;
    a.landed_rate = landed / n;
    a.success_rate = both / n;
    a.min_goal_distance_ratio = ratio / n;
    a.closest_approach /= n;
    if (a.touchdowns > 0) {
      a.touchdown_speed_mps = speed / a.touchdowns;
      a.tilt_error_rad = tilt / a.touchdowns;
    }
    results.push_back(a);
  }
  return results;
}

std::vector<AngleResult> run_benchmark(const TaskConfig& task, const ActorSnapshot& actor,
                                       const BenchmarkOptions& options) {
  return run_benchmark(task, &actor, options);
}

std::string format_table(const std::vector<AngleResult>& results) {
  std::ostringstream os;
  char line[256];
  std::snprintf(line, sizeof line, "%-10s %8s %8s %8s %8s %10s %9s %8s  %s\n", "angle", "episodes", "goal", "landed",
                "success", "td_speed", "td_tilt", "min_d/eps", "outcomes (landed/crashed/slid/tipped/oob/timeout)");
  os << line;
  for (const AngleResult& a : results) {
    char outcomes[96];
    std::snprintf(outcomes, sizeof outcomes, "%d/%d/%d/%d/%d/%d", a.outcome_counts[1], a.outcome_counts[2],
                  a.outcome_counts[3], a.outcome_counts[4], a.outcome_counts[5], a.outcome_counts[6]);
    std::snprintf(line, sizeof line, "%5.3f rad %8d %7.1f%% %7.1f%% %7.1f%% %7.2f m/s %5.3f rad %8.2f  %s\n",
                  a.angle_rad, a.episodes, 100 * a.goal_reached_rate, 100 * a.landed_rate, 100 * a.success_rate,
                  a.touchdown_speed_mps, a.tilt_error_rad, a.min_goal_distance_ratio, outcomes);
    os << line;
  }
  return os.str();
}

std::string to_json(const std::vector<AngleResult>& results) {
  nlohmann::json angles = nlohmann::json::array();
  for (const AngleResult& a : results) {
    nlohmann::json outcomes;
    for (int k = 0; k < kOutcomes; ++k) {
      outcomes[physics::to_string(static_cast<physics::Outcome>(k))] = a.outcome_counts[static_cast<std::size_t>(k)];
    }
    angles.push_back({{"angle_rad", a.angle_rad},
                      {"episodes", a.episodes},
                      {"goal_reached_rate", a.goal_reached_rate},
                      {"landed_rate", a.landed_rate},
                      {"success_rate", a.success_rate},
                      {"touchdown_speed_mps", a.touchdown_speed_mps},
                      {"tilt_error_rad", a.tilt_error_rad},
                      {"touchdowns", a.touchdowns},
                      {"min_goal_distance_ratio", a.min_goal_distance_ratio},
                      {"closest_approach",
                       {{"position", a.closest_approach[0]},
                        {"velocity", a.closest_approach[1]},
                        {"z_axis", a.closest_approach[2]},
                        {"angular_velocity", a.closest_approach[3]}}},
                      {"outcomes", outcomes}});
  }
  return nlohmann::json{{"angles", angles}}.dump(2);
}

std::string episodes_csv(const TaskConfig& task, const std::vector<AngleResult>& results, std::uint64_t seed) {
  std::ostringstream os;
  os << "angle_rad,seed,goal_reached,outcome,detail,touchdown_speed_mps,touchdown_normal_speed_mps,tilt_error_rad,"
        "touchdown_x_P,touchdown_y_P,closest_position,closest_velocity,closest_z_axis,closest_angular_velocity";
  for (const std::string& name : physics::DynamicsParams::names()) os << ',' << name;
  os << '\n';
  char line[512];
  for (std::size_t j = 0; j < results.size(); ++j) {
    const AngleResult& a = results[j];
    for (std::size_t i = 0; i < a.per_episode.size(); ++i) {
      const BenchmarkEpisode& e = a.per_episode[i];
      const std::uint64_t s = seed + 1000 * j + i;
      const physics::JudgeReport& r = e.report;
      std::snprintf(line, sizeof line, "%.6f,%llu,%d,%s,\"%s\",%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f",
                    a.angle_rad, static_cast<unsigned long long>(s), e.goal_reached ? 1 : 0,
                    physics::to_string(r.outcome), r.detail, r.touchdown_speed_mps, r.touchdown_normal_speed_mps,
                    r.tilt_error_rad, r.touchdown_p_PB_P.x(), r.touchdown_p_PB_P.y(), e.closest_parts[0],
                    e.closest_parts[1], e.closest_parts[2], e.closest_parts[3]);
      os << line;
      for (double v : benchmark_episode_start(task, a.angle_rad, s).mu.to_vector()) {
        std::snprintf(line, sizeof line, ",%.6g", v);
        os << line;
      }
      os << '\n';
    }
  }
  return os.str();
}

}  // namespace perch::training
