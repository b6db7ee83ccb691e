#pragma once
// A success-driven incline curriculum for training episodes (issue 13): the learner meets the
// inclines it fails on more often than the ones it has mastered. Uniform incline draws spend most
// fresh episodes on plates that are learned early (0 to π/8 succeed in the first half of the
// budget) while π/4's goal appears only in the last fifth; this moves those episodes to where the
// goal is still missed. The idea is the prioritised sampling of tasks by the learner's own
// record, as in Florensa et al. 2018 ("Automatic goal generation", goals the learner does not yet
// reach) and Jiang et al. 2021 ("Prioritized level replay"), here over one scalar context.
//
//   bins     [angle_min, angle_max] cut into B equal bins
//   record   each bin remembers whether the goal was reached in its last W fresh training episodes
//            (episodes reset to a demonstration state are not fresh and are not recorded)
//   draw     bin b with p_b = floor / B + (1 − floor) · w_b / Σ w, the incline uniform inside it;
//            w_b by the weighting:
//              miss      w_b = 1 − ŝ_b, the bin's miss rate (a bin with no record counts as missed)
//              frontier  w_b = ŝ_b (1 − ŝ_b), largest where the goal is reached half the time (the
//                        "goals of intermediate difficulty" of Florensa et al.; a bin with no
//                        record counts as ŝ = 1/2)
//            when Σ w = 0 (every bin mastered, or with frontier every bin all or nothing) the
//            draw is uniform
//
// Thread-safe: the rollout thread draws while the learner thread records (Trainer::run with
// threads = 2). No DDS, no physics: a pure sampler.

#include <deque>
#include <mutex>
#include <random>
#include <vector>

namespace perch::training {

class InclineSampler {
 public:
  enum class Weighting { kMiss, kFrontier };

  /// [min_rad, max_rad] with min ≤ max, bins ≥ 1, window ≥ 1, floor ∈ [0, 1]; throws
  /// std::invalid_argument naming the bad value otherwise.
  InclineSampler(double min_rad, double max_rad, int bins, int window, double floor,
                 Weighting weighting = Weighting::kMiss);

  /// An incline in [min_rad, max_rad], its bin drawn by the weighting's p_b (header).
  [[nodiscard]] double draw(std::mt19937_64& rng) const;
  /// One fresh training episode at `angle_rad` (clamped into the range) reached the goal or not.
  void record(double angle_rad, bool goal_reached);

  /// The probability of each bin's draw now (sums to 1).
  [[nodiscard]] std::vector<double> bin_probabilities() const;
  /// Each bin's goal rate over its window (0 for a bin with no record).
  [[nodiscard]] std::vector<double> bin_success() const;
  [[nodiscard]] int bin_of(double angle_rad) const;
  [[nodiscard]] int bins() const { return static_cast<int>(record_.size()); }

 private:
  [[nodiscard]] std::vector<double> probabilities_locked() const;

  double min_rad_, max_rad_;
  int window_;
  double floor_;
  Weighting weighting_;
  mutable std::mutex mutex_;
  std::vector<std::deque<bool>> record_;  // per bin, the last `window_` outcomes
};

}  // namespace perch::training
