#include "twin/trainer/dds_train.h"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <optional>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "perch_msgs/PolicyWeightsPubSubTypes.h"
#include "perch_msgs/TrainerDemandPubSubTypes.h"
#include "policy/weight_file.h"
#include "training/landing_task.h"
#include "training/trainer.h"
#include "twin/dds/dds_discovery.h"
#include "twin/dds/dds_endpoint.h"
#include "twin/dds/dds_names.h"
#include "twin/dds/dds_waiter.h"
#include "twin/dds/policy_weights_message.h"
#include "twin/dds/trainer_demand_message.h"
#include "twin/trainer/dds_episode_source.h"

namespace perch::twin {

namespace msg = perch_msgs::msg::dds_;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

void DdsTrainOptions::validate() const {
  const auto bad = [](const std::string& what) { throw std::invalid_argument("train --source dds: " + what); };
  validate_domain_id(domain_id);
  for (const auto& ns : ns_allow) validate_namespace(ns);
  if (publish_every_updates < 1) bad("publish every must be >= 1 update, got " + std::to_string(publish_every_updates));
  if (max_episodes < 0) bad("episodes must be >= 0, got " + std::to_string(max_episodes));
  if (!(idle_timeout_s >= 0)) bad("idle timeout must be >= 0 s, got " + std::to_string(idle_timeout_s));
  if (config.schedule.updates < 0) bad("updates must be >= 0, got " + std::to_string(config.schedule.updates));
  if (!resume.empty() && !out.empty()) bad("--resume " + resume.string() + " and --out " + out.string() + ": give one");
  (void)discovery_servers_from_env();  // a bad $PERCH_DISCOVERY_SERVERS, named before a run directory is made
}

namespace {

// Updates per chunk between polls: a few ms of work, so the stream readers are drained often.
constexpr std::int64_t kUpdateChunk = 25;
// A trainer demand is re-published at least this often while it trains (the noise anneals).
constexpr std::int64_t kDemandEveryUpdates = 500;

// Where a resumed run goes on from: its newest checkpoint, and the last weights version it
// published (final/ is written at every publication, the checkpoint less often).
struct ResumePoint {
  bool have = false;
  std::filesystem::path checkpoint;
  training::CheckpointState state;
  std::uint64_t weights_version = 0;
};

ResumePoint resume_point(const DdsTrainOptions& o, const std::optional<training::RunDirectory>& run) {
  ResumePoint p;
  if (o.resume.empty()) return p;
  p.have = run->latest_checkpoint(p.checkpoint, p.state);
  if (!p.have) {
    throw std::runtime_error("train --source dds: --resume " + o.resume.string() +
                             ": the run has no checkpoint yet (checkpoints/latest), nothing to resume; start it "
                             "again with --out");
  }
  p.weights_version = p.state.weights_version;
  training::CheckpointState final_state;
  if (run->final_state(final_state)) p.weights_version = std::max(p.weights_version, final_state.weights_version);
  // One number skipped: a trainer killed between publishing version V and recording it left V
  // with policies, which would take no other weights under that number.
  if (p.weights_version > 0) ++p.weights_version;
  return p;
}

// The DDS trainer's metrics.csv columns: what tells its run directories from in-process ones.
std::vector<std::string> metric_columns() {
  return {"q_updates", "env_steps", "episodes", "wall_s", "critic_loss", "q_mean", "weights_version"};
}

class DdsTrainerRunner {
 public:
  DdsTrainerRunner(const DdsTrainOptions& o, ShutdownSignal& shutdown)
      : o_(o),
        shutdown_(shutdown),
        run_(open_run(o)),
        resume_(resume_point(o, run_)),
        trainer_(o.config,
                 [task = o.config.task] {
                   return std::make_unique<training::LandingTask>(task, training::LandingTask::Mode::kLearning);
                 }),
        source_(o.config.task),
        dds_(disabled_until_enable({o.domain_id, "perch_trainer", "trainer"})),
        collector_(dds_, o.ns_allow, resume_.state.source_cursors),
        weights_(dds_, shared_topic(kPolicyWeightsTopic), "latched_writer"),
        demand_(dds_, shared_topic(kTrainerDemandTopic), "latched_writer") {
    collector_.attach_stop(shutdown_.condition());
    dds_.enable();  // every endpoint exists (DdsParticipantOptions::enabled)
    t0_ = Clock::now();
  }

  int run(DdsTrainReport& r) {
    const training::ScheduleConfig& sch = o_.config.schedule;
    const std::int64_t demo = trainer_.collect_demonstrations();
    if (resume_.have) {
      trainer_.td3().load(resume_.checkpoint);
      trainer_.td3().set_actor_average_steps(resume_.state.actor_average_steps);
      trainer_.restore(resume_.state.updates, resume_.state.env_steps, resume_.state.parameter_noise_sigma);
      r.updates = resume_.state.updates;
      last_checkpoint_ = r.updates;
      wall0_ = resume_.state.wall_s;
      spdlog::info(
          "train --source dds: resumed {} at {} updates ({} policy steps), weights version {} on, {} set(s) with "
          "episodes learned from before",
          resume_.checkpoint.string(), r.updates, resume_.state.env_steps, resume_.weights_version,
          resume_.state.source_cursors.size());
    }
    // Versions from 2 on: a policy participant's weights file is version 1 (perch policy
    // --weights-version), and only newer weights replace it (perch publish-weights starts at 2 too).
    r.last_version = std::max<std::uint64_t>(resume_.weights_version, 1);
    spdlog::info(
        "train --source dds: domain {}, {}, {} Q updates, weights every {} updates on {}, {} demo transitions, "
        "policy tick every {} physics steps",
        o_.domain_id, o_.ns_allow.empty() ? std::string("every twin set") : "sets " + join(o_.ns_allow), sch.updates,
        o_.publish_every_updates, shared_topic(kPolicyWeightsTopic), demo, source_.period_steps());
    std::int64_t next_publish = (r.updates / o_.publish_every_updates + 1) * o_.publish_every_updates;
    auto last_episode = Clock::now();
    bool episodes_done = false;
    for (;;) {
      const std::int64_t allowed = allowed_updates();
      const bool can_update = r.updates < allowed;
      // Wait for data only when there is nothing to learn from yet.
      bool ingested = false;
      for (CollectedEpisode& e : collector_.poll(can_update ? std::chrono::nanoseconds(0) : 100ms)) {
        ingest(e, r);
        last_episode = Clock::now();
        ingested = true;
      }
      // Enough data now: the sets hear it before the next chunk of updates, not after it (each
      // set still flies at most the one episode it started before this demand reaches it).
      if (ingested) publish_demand(r);
      if (o_.max_episodes > 0 && r.episodes_accepted >= static_cast<std::uint64_t>(o_.max_episodes)) {
        episodes_done = true;
      }
      const std::int64_t n =
          std::min({kUpdateChunk, allowed_updates() - r.updates, sch.updates - r.updates, next_publish - r.updates});
      if (n > 0) r.updates += trainer_.update_external(n);
      // The trainer starts asking for data: the actor goes out first, so that the episodes it asks
      // for fly the actor of their start, as an in-process episode does (the weights' lag cost a
      // throttled DDS run most of what it learned: docs/dds.md).
      if (starts_asking(r) && r.updates != r.last_version_updates && r.updates > 0) {
        publish(r);
        next_publish = (r.updates / o_.publish_every_updates + 1) * o_.publish_every_updates;
      }
      publish_demand(r);
      if (r.updates >= next_publish) {
        publish(r);
        next_publish = (r.updates / o_.publish_every_updates + 1) * o_.publish_every_updates;
      }
      if (shutdown_.requested()) break;
      if (r.updates >= sch.updates) break;
      if (episodes_done && r.updates >= std::min(allowed_updates(), sch.updates)) break;
      if (o_.idle_timeout_s > 0 && r.updates >= allowed_updates() &&
          Clock::now() - last_episode > std::chrono::duration<double>(o_.idle_timeout_s)) {
        spdlog::info("train --source dds: no episode for {} s: stopping", o_.idle_timeout_s);
        break;
      }
    }
    if (r.weights_published == 0 || r.last_version_updates != r.updates) publish(r);
    publish_demand(r, /*done=*/true);
    if (run_ && last_checkpoint_ != r.updates) save_checkpoint(r);  // the run's last state, as perch train
    r.collector = collector_.stats();
    // Latched: policies matched now receive the last weights before the trainer goes away.
    const eprosima::fastrtps::Duration_t ack(2, 0);
    if (weights_.matched_readers() > 0 &&
        weights_.raw().wait_for_acknowledgments(ack) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      spdlog::warn("train --source dds: last weights not acknowledged by every policy within 2 s");
    }
    // ... and waiting sets learn that no more data is wanted (else they fly on as if it were).
    if (demand_.matched_readers() > 0 &&
        demand_.raw().wait_for_acknowledgments(ack) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      spdlog::warn("train --source dds: the last trainer demand not acknowledged by every set within 2 s");
    }
    return shutdown_.signal_number() == 0 ? 0 : 128 + shutdown_.signal_number();
  }

 private:
  // The run directory: --resume's (opened: its command file gets this command line), a new one
  // at --out, or none.
  static std::optional<training::RunDirectory> open_run(const DdsTrainOptions& o) {
    if (!o.resume.empty()) {
      if (!is_dds_run_directory(o.resume)) {
        throw std::runtime_error("train --source dds: --resume " + o.resume.string() +
                                 " is not a run of the DDS trainer (its metrics.csv columns differ): resume it "
                                 "with --source local");
      }
      return training::RunDirectory::open(o.resume, o.command);
    }
    if (!o.out.empty()) return training::RunDirectory::create(o.out, o.config, metric_columns(), o.command);
    return std::nullopt;
  }

  static std::string join(const std::set<std::string>& s) {
    std::string out;
    for (const auto& x : s) out += (out.empty() ? "" : ",") + x;
    return out;
  }

  // The in-process schedule (Trainer::run): updates follow the collected policy steps.
  std::int64_t allowed_updates() const {
    const training::ScheduleConfig& sch = o_.config.schedule;
    const std::int64_t steps = trainer_.status().env_steps - sch.warmup_env_steps;
    if (steps < 0 || trainer_.status().episodes == 0) return 0;
    return static_cast<std::int64_t>(static_cast<double>(steps) / sch.env_steps_per_update);
  }

  void ingest(const CollectedEpisode& e, DdsTrainReport& r) {
    r.steps_received += e.steps.size();
    r.steps_by_ns[e.twin_ns] += e.steps.size();
    SourcedEpisode s;
    if (const std::string why = source_.convert(e, s, tolerance_scale(r)); !why.empty()) {
      ++r.episodes_rejected;
      spdlog::warn("train --source dds: rejected {}", why);
      return;
    }
    ++r.episodes_accepted;
    ++r.episodes_by_ns[e.twin_ns];
    r.steps_used += s.steps_used;
    r.transitions += s.episode.length();
    spdlog::info("train --source dds: {} episode {}: {} steps → {} transitions ({}, {}{})", e.twin_ns, e.episode_id,
                 e.steps.size(), s.episode.length(), e.finished.outcome().to_string(),
                 s.episode.end == training::EpisodeEnd::kTerminal ? "terminal" : "truncated",
                 s.goal_reached ? ", goal reached" : "");
    trainer_.add_external_episode(std::move(s.episode), s.goal_reached);
  }

  // The learning goal's tolerance scale now (the curriculum at the trainer's progress, as
  // LandingTask::set_progress): the source cuts episodes at it, and the demand tells the sets.
  double tolerance_scale(const DdsTrainReport& r) const {
    return training::curriculum_tolerance_scale(o_.config.task, trainer_.progress(r.updates));
  }

  // Data wanted now (the in-process schedule: no update allowed until more policy steps arrive).
  bool wants_data(const DdsTrainReport& r) const {
    return r.updates < o_.config.schedule.updates && r.updates >= allowed_updates();
  }
  // It wants data now and did not say so last.
  bool starts_asking(const DdsTrainReport& r) const { return wants_data(r) && !(last_more_ && *last_more_); }

  // TrainerDemand_ (idl/TrainerDemand.idl): data wanted while the trainer is data-bound (the
  // in-process schedule: no update allowed until more policy steps arrive), and the exploration
  // an in-process episode would fly with now. Written when "data wanted" flips, and every
  // kDemandEveryUpdates updates for the annealed noise; at the end, no more data.
  void publish_demand(DdsTrainReport& r, bool done = false) {
    const bool more = !done && wants_data(r);
    if (last_more_ && *last_more_ == more && r.updates - last_demand_updates_ < kDemandEveryUpdates) return;
    const training::TrainerStatus& s = trainer_.status();
    const TrainerDemandMsg m =
        to_message(r.updates, s.env_steps, more, trainer_.exploration_at(s.parameter_noise_sigma, r.updates),
                   o_.config.exploration.noise_free_probability, tolerance_scale(r));
    if (!demand_.write(m)) {
      spdlog::warn("train --source dds: trainer demand at {} updates not published", r.updates);
      return;
    }
    if (more && (!last_more_ || !*last_more_)) ++r.data_requests;
    last_more_ = more;
    last_demand_updates_ = r.updates;
  }

  void publish(DdsTrainReport& r) {
    const policy::Network<float>& actor = trainer_.td3().actor();
    const std::uint64_t version = r.last_version + 1;
    const PolicyWeightsMsg m = to_message(actor.spec(), actor.params(), version);
    if (!weights_.write(m)) {
      spdlog::warn("train --source dds: weights version {} not published", version);
      return;
    }
    r.last_version = version;
    r.last_version_updates = r.updates;
    ++r.weights_published;
    if (run_) save_run(r);
    if (!o_.quiet) {
      spdlog::info(
          "train --source dds: weights version {} published at {} updates ({} episodes, {} transitions, "
          "critic loss {:.4f}, Q {:.3f})",
          version, r.updates, r.episodes_accepted, r.transitions, trainer_.status().last.critic_loss,
          trainer_.status().last.q_mean);
    }
  }

  training::CheckpointState checkpoint_state(const DdsTrainReport& r) const {
    const training::TrainerStatus& s = trainer_.status();
    training::CheckpointState c;
    c.updates = r.updates;
    c.env_steps = s.env_steps;
    c.parameter_noise_sigma = s.parameter_noise_sigma;
    c.wall_s = wall0_ + std::chrono::duration<double>(Clock::now() - t0_).count();
    c.weights_version = r.last_version;
    c.source_cursors = collector_.cursors();
    c.actor_average_steps = trainer_.td3().actor_average_steps();
    return c;
  }

  void save_checkpoint(const DdsTrainReport& r) {
    run_->save_checkpoint(trainer_.td3(), checkpoint_state(r));
    last_checkpoint_ = r.updates;
  }

  // The run directory at a publication: a metrics row and final/ (the published actor); a
  // checkpoint on the config's schedule (schedule.checkpoint_every_updates), as perch train does.
  void save_run(const DdsTrainReport& r) {
    const training::CheckpointState state = checkpoint_state(r);
    const training::TrainerStatus& s = trainer_.status();
    run_->append_metrics({static_cast<double>(r.updates), static_cast<double>(s.env_steps),
                          static_cast<double>(r.episodes_accepted), state.wall_s, s.last.critic_loss, s.last.q_mean,
                          static_cast<double>(r.last_version)});
    run_->save_final(trainer_.td3(), state);
    if (r.updates - last_checkpoint_ >= o_.config.schedule.checkpoint_every_updates) save_checkpoint(r);
  }

  DdsTrainOptions o_;
  ShutdownSignal& shutdown_;
  std::optional<training::RunDirectory> run_;
  ResumePoint resume_;
  Clock::time_point t0_;
  double wall0_ = 0.0;                // training wall time before this process (a resumed run), s
  std::int64_t last_checkpoint_ = 0;  // updates at the newest checkpoint
  training::Trainer trainer_;
  DdsEpisodeSource source_;
  DdsParticipant dds_;
  EpisodeCollector collector_;
  DdsWriter<msg::PolicyWeights_PubSubType> weights_;
  DdsWriter<msg::TrainerDemand_PubSubType> demand_;
  std::optional<bool> last_more_;         // "data wanted" as last published
  std::int64_t last_demand_updates_ = 0;  // updates at the last published demand
};

}  // namespace

bool is_dds_run_directory(const std::filesystem::path& dir) {
  std::ifstream metrics(dir / "metrics.csv");
  std::string header, want;
  std::getline(metrics, header);
  for (const auto& c : metric_columns()) want += (want.empty() ? "" : ",") + c;
  return header == want;
}

int run_dds_trainer(const DdsTrainOptions& options, ShutdownSignal& shutdown, DdsTrainReport* report) {
  options.validate();
  DdsTrainReport r;
  DdsTrainerRunner runner(options, shutdown);
  const int rc = runner.run(r);
  std::string by_ns;
  for (const auto& [ns, n] : r.episodes_by_ns) {
    by_ns += (by_ns.empty() ? "" : ", ") + ns + " " + std::to_string(n) + " episodes/" +
             std::to_string(r.steps_by_ns[ns]) + " steps";
  }
  const CollectorStats& c = r.collector;
  spdlog::info(
      "train --source dds: {}: episodes accepted {} ({}), rejected {}; steps received {}, used {}; transitions {}; "
      "updates {}; weights published {} (last version {}); collector: steps {}, duplicates {}, missing {}, "
      "malformed {}, unknown namespace {}, incomplete episodes {}, partial episodes {} (taken back {}), already "
      "trained {}",
      rc == 0 ? "done" : "interrupted", r.episodes_accepted, by_ns, r.episodes_rejected, r.steps_received, r.steps_used,
      r.transitions, r.updates, r.weights_published, r.last_version, c.steps_accepted, c.duplicate_steps,
      c.missing_steps, c.malformed, c.unknown_namespace, c.incomplete_episodes, c.partial_episodes,
      c.partial_episodes_taken_back, c.already_trained);
  if (report != nullptr) *report = r;
  return rc;
}

}  // namespace perch::twin
