#pragma once
// Choosing a run's policy on validation episodes (design.md §8: tune on a seed range of your own;
// the benchmark's seeds are for reporting only). TD3's final weights swing by 20-35 points of
// success between checkpoints 10,240 updates apart (docs/results.md, issue 14), so a run's best
// policy is often an earlier checkpoint's actor or its Polyak-averaged target actor. This is the
// checkpoint choice of docs/results.md, done by one command (`perch select`) instead of by hand:
// every candidate flies the same validation episodes; the best mean success over the angles wins,
// the later one on a tie (the final weights last of all).

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "training/landing_benchmark.h"
#include "training/training_config.h"

namespace perch::training {

/// One policy a run can ship: a checkpoint's actor or target actor, or the final actor.
struct SelectionCandidate {
  std::string name;             ///< e.g. "u20480/actor", "u20480/actor_target", "final/actor"
  std::filesystem::path path;   ///< its weights file
  std::int64_t updates = 0;     ///< the Q-function updates it was saved after
  std::vector<double> success;  ///< validation success rate per angle (filled by select_checkpoint)
  double mean_success = 0.0;    ///< their mean
};

/// The candidates of a run folder (run_directory.h) in training order: each checkpoints/u<N>
/// (ascending N) with actor.pnw, actor_target.pnw and actor_average.pnw (td3.average_actor_last)
/// where present, then final/actor.pnw unless it is the last checkpoint's actor byte for byte.
/// Throws std::runtime_error naming the folder when it holds none.
[[nodiscard]] std::vector<SelectionCandidate> selection_candidates(const std::filesystem::path& run);

/// The index of the best candidate: the highest mean_success, the later one on a tie.
/// Throws std::invalid_argument on an empty list.
[[nodiscard]] std::size_t best_candidate(const std::vector<SelectionCandidate>& candidates);

/// The benchmark's seeds for `angles` × `episodes` (BenchmarkOptions) start at `benchmark_seed`;
/// true when the validation seeds [seed + 1000 j + i] of `options` meet any of the benchmark's
/// seeds of the contract (design.md §8: 7 angles × 100 episodes from 20260101).
[[nodiscard]] bool overlaps_benchmark_seeds(const BenchmarkOptions& options, std::uint64_t benchmark_seed = 20260101,
                                            int contract_angles = 7, int contract_episodes = 100);

/// Evaluates every candidate on the same validation episodes (`options`) under each task of
/// `tasks` (e.g. the config's, nominal and randomized) and fills success (per task, per angle)
/// and mean_success. Throws std::invalid_argument if `options` overlaps the benchmark's seeds or
/// `tasks` is empty, std::runtime_error on an unreadable weights file.
void evaluate_candidates(const std::vector<TaskConfig>& tasks, const BenchmarkOptions& options,
                         std::vector<SelectionCandidate>& candidates);

}  // namespace perch::training
