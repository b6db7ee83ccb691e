#pragma once
// The landing benchmark of design.md §8: per incline angle, N episodes from fixed evaluation seeds
// (goal drawn as in training), the deterministic policy, and each episode run on in the twin to
// the judge's verdict. Reports the goal-reached rate (the sparse goal of eq. 6.1–6.2 hit at any
// step before the first contact), the landed rate (the judge says landed), success (both), and
// touchdown speed and tilt error.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "physics/landing_judge.h"
#include "training/landing_task.h"
#include "training/rollout.h"
#include "training/training_config.h"

namespace perch::training {

/// One benchmark episode: how close it came to the goal and what the judge said.
struct BenchmarkEpisode {
  bool goal_reached = false;    ///< sparse goal hit at some step before the first contact
  physics::JudgeReport report;  ///< the twin's landing judge at the end
  /// goal_part_ratios (position, velocity, z-axis, ω) at the step closest to the goal, the one
  /// with the smallest largest ratio.
  Eigen::Vector4d closest_parts = Eigen::Vector4d::Zero();
  /// min over steps of max_k |k_g − k|/ε_k (< 1: the goal was reached).
  [[nodiscard]] double min_ratio() const { return closest_parts.maxCoeff(); }
};

struct AngleResult {
  double angle_rad = 0.0;
  int episodes = 0;
  double goal_reached_rate = 0.0;        ///< sparse goal hit at any step before the first contact
  double landed_rate = 0.0;              ///< the landing judge said landed
  double success_rate = 0.0;             ///< both (design.md §8's success)
  double touchdown_speed_mps = -1.0;     ///< mean |v| at the first feet-first touchdown (−1: none)
  double tilt_error_rad = -1.0;          ///< mean angle(z_B, plate normal) at that touchdown (−1: none)
  int touchdowns = 0;                    ///< episodes with a feet-first touchdown
  double min_goal_distance_ratio = 0.0;  ///< mean over episodes of min_t max_k |k_g − k|/ε_k (< 1: reached)
  /// Mean over episodes of goal_part_ratios (position, velocity, z-axis, ω) at each episode's
  /// closest approach: which tolerance the misses miss.
  Eigen::Vector4d closest_approach = Eigen::Vector4d::Zero();
  std::vector<int> outcome_counts;  ///< per physics::Outcome value
  /// Every episode, in seed order (episode i: seed + 1000 j + i), for per-episode reports.
  std::vector<BenchmarkEpisode> per_episode;
};

struct BenchmarkOptions {
  std::vector<double> angles_rad;  ///< default: the seven benchmark angles
  int episodes = 100;
  std::uint64_t seed = 20260101;  ///< episode i of angle j uses seed + 1000·j + i
  int threads = 2;                ///< episodes split over this many threads (1 or 2)
};

/// Called after the reset and after every policy step (e.g. to record the episode for the viewer).
using BenchmarkObserver = std::function<void(const LandingTask& task)>;

/// Runs one benchmark episode on `task` (Mode::kBenchmark) from the start drawn with `seed`.
[[nodiscard]] BenchmarkEpisode run_benchmark_episode(LandingTask& task, const TaskConfig& config,
                                                     const ActorSnapshot& actor, double angle_rad, std::uint64_t seed,
                                                     const BenchmarkObserver& observer = {});

/// The same episode (same seed, same start) flown by the task's demonstrator instead of an actor.
[[nodiscard]] BenchmarkEpisode run_demonstrator_episode(LandingTask& task, const TaskConfig& config, double angle_rad,
                                                        std::uint64_t seed, const BenchmarkObserver& observer = {});

/// The task config that trained a weights file: `config_override` if given, else NAME.config.toml
/// beside NAME.pnw (a shipped model), else the run's config.toml beside or above the weights file
/// (RUN/final/actor.pnw), else the defaults.
[[nodiscard]] TaskConfig task_config_for_weights(const std::filesystem::path& weights,
                                                 const std::filesystem::path& config_override = {});

/// Runs the benchmark for an actor under the task config (randomize_dynamics as configured).
[[nodiscard]] std::vector<AngleResult> run_benchmark(const TaskConfig& task, const ActorSnapshot& actor,
                                                     const BenchmarkOptions& options);
/// actor == nullptr: the task's demonstrator flies the benchmark (its own success rates, for
/// comparison with the policies learned from it).
[[nodiscard]] std::vector<AngleResult> run_benchmark(const TaskConfig& task, const ActorSnapshot* actor,
                                                     const BenchmarkOptions& options);

/// The table for people.
[[nodiscard]] std::string format_table(const std::vector<AngleResult>& results);
/// `{"angles": [{"angle_rad", "episodes", "goal_reached_rate", "landed_rate", ...}, ...]}`.
[[nodiscard]] std::string to_json(const std::vector<AngleResult>& results);
/// One CSV row per episode (header first): angle, seed, goal reached, the judge's outcome and
/// detail, touchdown speed / normal speed / tilt / offset, the closest approach's goal-part
/// ratios, then μ's values (physics::DynamicsParams::names()) as the episode drew them.
[[nodiscard]] std::string episodes_csv(const TaskConfig& task, const std::vector<AngleResult>& results,
                                       std::uint64_t seed);

}  // namespace perch::training
