#pragma once
// Streaming finished episodes from twin sets to trainers (design.md §6, Ape-X style): every twin
// publishes each physics step it runs on the shared topic rt/perch/episode_step and an
// EpisodeEvent_ at each episode's start (seed, μ) and end (outcome, step count) on
// rt/perch/episode_event. A trainer's EpisodeCollector gathers them from any number of twin sets
// and hands out each finished episode exactly once, with its steps 0..n-1 each exactly once and
// in order; duplicates, gaps and malformed samples are rejected, logged and counted. Episodes are
// told apart by (namespace, source participant, id): a set killed mid-episode leaves a partial
// episode, dropped (logged, counted) when its participant leaves or the set starts again, and the
// restarted set is collected as before (issue 18, docs/dds.md "Faults").

#include <algorithm>
#include <chrono>
#include <compare>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "perch_msgs/EpisodeEventPubSubTypes.h"
#include "perch_msgs/EpisodeStepPubSubTypes.h"
#include "perch_msgs/LandingGoal.h"
#include "twin/dds/dds_endpoint.h"
#include "twin/dds/dds_waiter.h"

namespace perch::twin {

using EpisodeStepMsg = perch_msgs::msg::dds_::EpisodeStep_;
using EpisodeEventMsg = perch_msgs::msg::dds_::EpisodeEvent_;

/// Twin side: publishes the steps and events of this twin set's episodes.
class EpisodeStreamWriter {
 public:
  /// `twin_ns`: this set's namespace (validated), stamped on every sample.
  EpisodeStreamWriter(DdsParticipant& participant, const std::string& twin_ns);

  /// EPISODE_STARTED with the seed and μ (names and values, same length ≤ 32), and the plate
  /// angle and goal of `goal` (the episode's LandingGoal_; NaN fields when null); `perch_commit`:
  /// the twin cuts the motors once the goal is reached in flight (a benchmark episode);
  /// `observation_seed`: the seed of μ's observation channel (none: observation_seed_of_episode(seed)).
  [[nodiscard]] bool publish_start(std::uint64_t episode_id, std::uint64_t seed,
                                   const std::vector<std::string>& mu_names, const std::vector<double>& mu,
                                   const perch_msgs::msg::dds_::LandingGoal_* goal = nullptr, bool perch_commit = false,
                                   std::optional<std::uint64_t> observation_seed = {});
  /// One step; twin_ns is overwritten with this writer's namespace.
  [[nodiscard]] bool publish_step(EpisodeStepMsg& step);
  /// EPISODE_FINISHED: `event` carries the outcome fields; kind, twin_ns and episode_id are set here.
  [[nodiscard]] bool publish_end(EpisodeEventMsg& event);
  /// Blocks until every matched trainer acknowledged everything published (or `timeout`):
  /// call before the participant goes away, or a sample still being repaired is lost.
  [[nodiscard]] bool wait_delivered(std::chrono::milliseconds timeout);
  /// Trainers currently matched on both the step and the event topic.
  [[nodiscard]] int matched_trainers() const { return std::min(steps_.matched_readers(), events_.matched_readers()); }

 private:
  std::string twin_ns_;
  DdsWriter<perch_msgs::msg::dds_::EpisodeStep_PubSubType> steps_;
  DdsWriter<perch_msgs::msg::dds_::EpisodeEvent_PubSubType> events_;
};

/// One finished episode as a trainer receives it.
struct CollectedEpisode {
  std::string twin_ns;
  /// The twin set's participant that flew it (its GUID prefix, 24 hex digits): a set restarted
  /// under the same namespace numbers its episodes from 1 again under a new source.
  std::string source;
  std::uint64_t episode_id = 0;
  EpisodeEventMsg started;            ///< seed and μ
  EpisodeEventMsg finished;           ///< outcome, step count, touchdown figures
  std::vector<EpisodeStepMsg> steps;  ///< steps[k].step == k, k = 0 .. finished.step_count-1
};

/// What the collector saw; every reject is also logged with its reason.
struct CollectorStats {
  std::uint64_t steps_accepted = 0;
  std::uint64_t episodes_completed = 0;
  /// A step seen before, or a sample of an episode already done with (e.g. a set re-matched after
  /// an outage longer than its lease re-sends its history).
  std::uint64_t duplicate_steps = 0;
  std::uint64_t missing_steps = 0;        ///< steps skipped over (a gap), summed
  std::uint64_t malformed = 0;            ///< non-finite values, bad namespace, events out of protocol
  std::uint64_t unknown_namespace = 0;    ///< not in the allow-list (when one is given)
  std::uint64_t incomplete_episodes = 0;  ///< FINISHED with fewer or more steps than announced
  /// Episodes cut off without FINISHED because their set's participant left (killed: its lease
  /// expired) or the set restarted under the same namespace (a new source started an episode).
  std::uint64_t partial_episodes = 0;
  /// Of those dropped because their participant left: taken back because it was not gone (this
  /// trainer, or the link, stalled past the lease) and the episode's next step came after all.
  std::uint64_t partial_episodes_taken_back = 0;
  std::uint64_t already_trained = 0;  ///< samples of episodes at or below a resume cursor, skipped
};

/// Per source ("<ns>/<source>"), the newest episode id the collector is done with (handed out or
/// dropped). A trainer saves these with its checkpoint; a resumed trainer passes them back so
/// that episodes it learned from before, re-delivered from the sets' transient-local history,
/// are skipped: no episode is counted twice.
using StreamCursors = std::map<std::string, std::uint64_t>;

/// Trainer side: collects episodes from every twin set on the domain.
class EpisodeCollector {
 public:
  /// `allowed_namespaces` empty: accept every valid namespace; otherwise only these. `resume`:
  /// cursors of an earlier run (cursors()); episodes at or below them are skipped.
  explicit EpisodeCollector(DdsParticipant& participant, std::set<std::string> allowed_namespaces = {},
                            StreamCursors resume = {});

  /// Waits up to `timeout` for samples (WaitSet, no busy wait) and returns the episodes that
  /// completed, each once. Returns early when `stop` (if given) triggers.
  [[nodiscard]] std::vector<CollectedEpisode> poll(std::chrono::nanoseconds timeout);
  /// Attach this to stop a poll() from another thread (e.g. ShutdownSignal's condition).
  void attach_stop(eprosima::fastdds::dds::Condition& stop) { waiter_.attach(stop); }
  [[nodiscard]] const CollectorStats& stats() const { return stats_; }
  /// Where each source stands now (save with a checkpoint, pass to a resumed collector).
  [[nodiscard]] const StreamCursors& cursors() const { return cursors_; }

 private:
  struct Pending {
    std::optional<EpisodeEventMsg> started;
    std::optional<EpisodeEventMsg> finished;
    std::vector<EpisodeStepMsg> steps;
    bool corrupt = false;
    std::uint64_t seen_to = 0;  // corrupt: one past the highest step seen
  };
  struct Key {
    std::string ns, source;
    std::uint64_t episode_id = 0;
    [[nodiscard]] std::string source_key() const { return ns + "/" + source; }
    auto operator<=>(const Key&) const = default;
  };

  [[nodiscard]] bool namespace_ok(const std::string& ns, const char* what);
  // Whether the sample belongs to an episode a resume cursor says was trained on (counted once).
  [[nodiscard]] bool already_trained(const Key& key);
  void on_step(EpisodeStepMsg& step, const std::string& source);
  void on_event(const EpisodeEventMsg& event, const std::string& source);
  void try_complete(const Key& key, std::vector<CollectedEpisode>& out);
  // Drops the pending episodes that will never complete: every one of `gone` (a source that
  // left), or the unfinished ones of namespace `ns` from every source but `newer` (a set
  // restarted under that namespace).
  void drop_partial(const std::string& ns, const std::string& gone, const std::string& newer, const char* why);
  // A sample of an episode dropped because its source left: its next step (`step`) or its
  // FINISHED event takes the episode back (pending again, no longer counted as partial).
  void take_back(const Key& key, std::uint64_t step, bool finished_event);
  void finish(const Key& key);

  std::set<std::string> allowed_;
  DdsReader<perch_msgs::msg::dds_::EpisodeStep_PubSubType> steps_;
  DdsReader<perch_msgs::msg::dds_::EpisodeEvent_PubSubType> events_;
  DdsWaiter waiter_;
  std::map<Key, Pending> pending_;
  std::set<Key> done_;
  // Episodes dropped because their source left, kept to be taken back if the episode's next step
  // still comes (a stall past the lease, not a death); cleared when the set restarts.
  std::map<Key, Pending> left_;
  std::vector<Key> touched_;
  StreamCursors cursors_;
  StreamCursors resume_;
  std::set<std::string> resume_logged_;              // sources whose skipped history was logged
  std::set<std::string> late_logged_;                // sources whose samples after an episode's end were logged
  std::map<std::string, std::string> source_of_ns_;  // the newest source seen per namespace
  std::map<std::string, std::set<std::string>> sources_of_ns_;  // every source seen per namespace
  std::set<std::string> shared_ns_logged_;                      // namespaces found shared, logged once
  CollectorStats stats_;
};

/// A participant's GUID prefix as 24 hex digits (a CollectedEpisode's source).
[[nodiscard]] std::string source_id(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix);

/// The seed of an episode's observation noise (physics::ObservationChannel) from the seed its
/// STARTED event carries: the twin draws observed_state with it, and a trainer rebuilds what the
/// policy saw from the streamed truth with it (a stream apart from μ's draw). Task episodes of a
/// self-driven twin use training::observation_seed instead, as in-process.
[[nodiscard]] std::uint64_t observation_seed_of_episode(std::uint64_t episode_seed);

}  // namespace perch::twin
