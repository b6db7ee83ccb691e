#pragma once
// The trainer fed over DDS (`perch train --source dds`, design.md §6, Ape-X style): collects the episodes
// that any number of twin sets stream (EpisodeCollector, episode_stream.h), turns them into replay
// rows (DdsEpisodeSource, dds_episode_source.h), runs TD3 + HER updates on them
// (training::Trainer::update_external, thesis Alg. 4–5) at the config's ratio of policy steps per
// update, and publishes the actor on rt/perch/policy_weights (PolicyWeights_, latched) every K
// updates and at the end, for the policy participants to pick up by version.
//
// Schedule: like the in-process run, updates may run while
//   env_steps ≥ schedule.warmup_env_steps + schedule.env_steps_per_update · updates,
// where env_steps counts the policy steps (transitions) of the accepted episodes. Updates run in
// chunks between polls so the episode stream never waits on a long burst of updates.
// The run ends at schedule.updates (or --updates), after --episodes accepted episodes (the
// updates their data allows are still run), after --idle-timeout without a new episode, or on
// SIGINT/SIGTERM; each ends with a final weights publication.
//
// Faults (issue 18, docs/dds.md "Faults"): a set killed mid-episode costs that partial episode
// (the collector drops it when the set's participant leaves or the set starts again, logged) and
// nothing else; a trainer killed and resumed (`resume`) goes on from its checkpoint without
// learning from an episode twice.

#include <cstdint>
#include <filesystem>
#include <map>
#include <set>
#include <string>

#include "training/run_directory.h"
#include "training/training_config.h"
#include "twin/dds/episode_stream.h"

namespace perch::twin {

class ShutdownSignal;

struct DdsTrainOptions {
  int domain_id = 0;                ///< DDS domain, 0..232
  std::set<std::string> ns_allow;   ///< accept only these twin sets (empty: every set)
  training::TrainingConfig config;  ///< task, TD3, HER, demos, schedule (schedule.threads unused)
  /// K: weights published every K updates (≥ 1), and whenever the trainer starts asking for data
  /// after updating (TrainerDemand_): new episodes fly the actor of their start.
  std::int64_t publish_every_updates = 1000;
  std::int64_t max_episodes = 0;  ///< stop after this many accepted episodes (0: no limit)
  double idle_timeout_s = 0.0;    ///< stop when no episode arrived for this long, s (0: never)
  /// If set: a run directory as `perch train` writes (training/run_directory.h: config.toml, seed,
  /// command, git_revision, metrics.csv): a metrics row and final/ at each publication, a checkpoint
  /// every schedule.checkpoint_every_updates and at the end.
  std::filesystem::path out;
  /// If set: resume this run directory (written by an earlier `perch train --source dds --out`)
  /// from its latest checkpoint: its config (`config` must be it), TD3's weights and counters, the
  /// weights version (policies take only newer ones) and the stream cursors (episodes learned
  /// from before, re-delivered by the sets' transient-local history, are skipped). R starts
  /// empty, as an in-process resume's (training/run_directory.h). Excludes `out`.
  std::filesystem::path resume;
  std::string command = "perch train --source dds";  ///< the command line, for the run directory
  bool quiet = false;                                ///< no per-publication progress lines

  /// Throws std::invalid_argument naming the bad field and value.
  void validate() const;
};

/// What a run did (also printed as its last line).
struct DdsTrainReport {
  std::uint64_t episodes_accepted = 0;
  std::uint64_t episodes_rejected = 0;  ///< by DdsEpisodeSource (reason logged)
  std::uint64_t steps_received = 0;     ///< physics steps of every collected episode
  std::uint64_t steps_used = 0;         ///< physics steps the accepted episodes' rows cover
  std::int64_t transitions = 0;         ///< policy steps stored in R
  std::uint64_t data_requests = 0;      ///< times the trainer asked its sets for data again (TrainerDemand_)
  std::int64_t updates = 0;
  std::uint64_t weights_published = 0;
  std::uint64_t last_version = 0;                       ///< version of the last weights message (0: none)
  std::int64_t last_version_updates = -1;               ///< updates the last published weights had seen
  std::map<std::string, std::uint64_t> episodes_by_ns;  ///< accepted, per twin set
  std::map<std::string, std::uint64_t> steps_by_ns;     ///< physics steps received, per twin set
  CollectorStats collector;                             ///< the collector's own rejects and counts
};

/// Whether `dir` is a run directory the DDS trainer wrote (its metrics.csv header), as opposed to
/// an in-process `perch train` run: each resumes only its own kind.
[[nodiscard]] bool is_dds_run_directory(const std::filesystem::path& dir);

/// Runs the DDS trainer until one of the end conditions above. Returns the process exit code:
/// 0 done, 130 interrupted by a signal (weights still published). `report` (if given) is filled.
[[nodiscard]] int run_dds_trainer(const DdsTrainOptions& options, ShutdownSignal& shutdown,
                                  DdsTrainReport* report = nullptr);

}  // namespace perch::twin
