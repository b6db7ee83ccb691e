#pragma once
// A training run's folder (style.md §5: record the seed and the whole config with every run):
//
//   RUN/config.toml      the full resolved config (every field), seed included
//   RUN/seed             the seed, alone
//   RUN/git_revision     `git describe --always --dirty` of the source tree at the start
//   RUN/command          the command line that started (or resumed) the run
//   RUN/metrics.csv      one row per progress evaluation (columns: docs/results.md; the viewer
//                        reads q_updates and success_<angle_rad>, docs/viewer.md)
//   RUN/checkpoints/u<N>/  TD3 weights (td3.h save) + state.json (counters, σ) after N updates
//   RUN/checkpoints/latest the name of the newest complete checkpoint (written last, atomically)
//   RUN/final/actor.pnw  the final actor (and the other nets) when the run ends or is interrupted
//
// The replay buffers are not saved (1e6 transitions): a resumed run restores the weights and
// counters, refills R_D with the same demonstrations and R with fresh rollouts.

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "training/td3.h"
#include "training/training_config.h"

namespace perch::training {

struct CheckpointState {
  std::int64_t updates = 0;
  std::int64_t env_steps = 0;
  double parameter_noise_sigma = 0.0;
  double wall_s = 0.0;  ///< training wall time so far, s
  /// A trainer fed over DDS (twin/trainer/dds_train.h): the version of the last weights it
  /// published (a resumed trainer goes on from there: policies take only newer versions) and,
  /// per external episode source, the newest episode it consumed (not learned from twice).
  /// Written to state.json only when set.
  std::uint64_t weights_version = 0;
  std::map<std::string, std::uint64_t> source_cursors;
  /// Actor steps in actor_average.pnw (Td3::actor_average_steps); written only when set.
  std::int64_t actor_average_steps = 0;
};

class RunDirectory {
 public:
  /// Creates a new run folder (must not hold a config.toml yet) and writes config, seed, git
  /// revision, command and the metrics header.
  static RunDirectory create(const std::filesystem::path& dir, const TrainingConfig& config,
                             const std::vector<std::string>& metric_columns, const std::string& command);
  /// Opens an existing run for resuming: reads its config; metrics rows append.
  static RunDirectory open(const std::filesystem::path& dir, const std::string& command);

  [[nodiscard]] const std::filesystem::path& path() const { return dir_; }
  [[nodiscard]] const TrainingConfig& config() const { return config_; }

  /// Appends one metrics row (values in column order) and flushes.
  void append_metrics(const std::vector<double>& values);
  /// Writes checkpoints/u<N> and then points checkpoints/latest at it.
  void save_checkpoint(const Td3& td3, const CheckpointState& state);
  /// The newest checkpoint's folder and state; false when there is none.
  [[nodiscard]] bool latest_checkpoint(std::filesystem::path& dir, CheckpointState& state) const;
  /// Writes final/ (all nets; final/actor.pnw is the policy to ship).
  void save_final(const Td3& td3, const CheckpointState& state);
  /// final/'s state; false when there is none.
  [[nodiscard]] bool final_state(CheckpointState& state) const;

 private:
  RunDirectory(std::filesystem::path dir, TrainingConfig config);
  std::filesystem::path dir_;
  TrainingConfig config_;
};

/// `git describe --always --dirty` of the source tree, or "unknown".
[[nodiscard]] std::string git_revision();

}  // namespace perch::training
