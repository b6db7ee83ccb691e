#include "twin/dds/episode_stream.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "twin/dds/dds_convert.h"
#include "twin/dds/dds_names.h"

namespace perch::twin {

namespace msg = perch_msgs::msg::dds_;

EpisodeStreamWriter::EpisodeStreamWriter(DdsParticipant& participant, const std::string& twin_ns)
    : twin_ns_((validate_namespace(twin_ns), twin_ns)),
      steps_(participant, shared_topic(kEpisodeStepTopic), "stream_writer"),
      events_(participant, shared_topic(kEpisodeEventTopic), "stream_writer") {}

bool EpisodeStreamWriter::publish_start(std::uint64_t episode_id, std::uint64_t seed,
                                        const std::vector<std::string>& mu_names, const std::vector<double>& mu,
                                        const msg::LandingGoal_* goal, bool perch_commit,
                                        std::optional<std::uint64_t> observation_seed) {
  if (mu_names.size() != mu.size() || mu.size() > 32) {
    throw std::invalid_argument("episode stream: " + std::to_string(mu_names.size()) + " μ names for " +
                                std::to_string(mu.size()) + " values (at most 32)");
  }
  EpisodeEventMsg e;
  e.twin_ns(twin_ns_);
  e.kind(msg::EPISODE_STARTED);
  e.episode_id(episode_id);
  e.seed(seed);
  for (const auto& name : mu_names) e.mu_names().emplace_back(name);
  e.mu(mu);
  e.perch_commit(perch_commit);
  e.observation_seed(observation_seed.value_or(observation_seed_of_episode(seed)));
  if (goal != nullptr) {
    e.plate_angle_rad(goal->plate_angle_rad());
    e.goal_p_W(goal->p_W());
    e.goal_v_W(goal->v_W());
    e.goal_z_axis_W(goal->z_axis_W());
    e.goal_w_B(goal->w_B());
  } else {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    e.plate_angle_rad(nan);
    e.goal_p_W({nan, nan, nan});
    e.goal_v_W({nan, nan, nan});
    e.goal_z_axis_W({nan, nan, nan});
    e.goal_w_B({nan, nan, nan});
  }
  return events_.write(e);
}

bool EpisodeStreamWriter::publish_step(EpisodeStepMsg& step) {
  step.twin_ns(twin_ns_);
  return steps_.write(step);
}

bool EpisodeStreamWriter::publish_end(EpisodeEventMsg& event) {
  event.twin_ns(twin_ns_);
  event.kind(msg::EPISODE_FINISHED);
  return events_.write(event);
}

bool EpisodeStreamWriter::wait_delivered(std::chrono::milliseconds timeout) {
  // One deadline for both writers: `timeout` bounds the whole wait.
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  const auto remaining = [&] {
    const auto left =
        std::max(std::chrono::steady_clock::duration::zero(), deadline - std::chrono::steady_clock::now());
    const auto s = std::chrono::duration_cast<std::chrono::seconds>(left);
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(left - s);
    return eprosima::fastrtps::Duration_t(static_cast<int32_t>(s.count()), static_cast<uint32_t>(ns.count()));
  };
  using eprosima::fastrtps::types::ReturnCode_t;
  return steps_.raw().wait_for_acknowledgments(remaining()) == ReturnCode_t::RETCODE_OK &&
         events_.raw().wait_for_acknowledgments(remaining()) == ReturnCode_t::RETCODE_OK;
}

std::string source_id(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix) {
  static const char* const kHex = "0123456789abcdef";
  std::string out;
  for (const auto b : prefix.value) {
    out += kHex[(b >> 4) & 0xF];
    out += kHex[b & 0xF];
  }
  return out;
}

EpisodeCollector::EpisodeCollector(DdsParticipant& participant, std::set<std::string> allowed_namespaces,
                                   StreamCursors resume)
    : allowed_(std::move(allowed_namespaces)),
      steps_(participant, shared_topic(kEpisodeStepTopic), "stream_reader"),
      events_(participant, shared_topic(kEpisodeEventTopic), "stream_reader"),
      cursors_(resume),
      resume_(std::move(resume)) {
  for (const auto& ns : allowed_) validate_namespace(ns);
  waiter_.attach(steps_.data_condition());
  waiter_.attach(events_.data_condition());
  steps_.track_unmatched_writers();
  waiter_.attach(steps_.events_condition());  // a set's writer unmatched: its partial episode goes
}

bool EpisodeCollector::namespace_ok(const std::string& ns, const char* what) {
  try {
    validate_namespace(ns);
  } catch (const std::invalid_argument& e) {
    ++stats_.malformed;
    spdlog::warn("episode collector: rejected {}: {}", what, e.what());
    return false;
  }
  if (!allowed_.empty() && allowed_.count(ns) == 0) {
    ++stats_.unknown_namespace;
    spdlog::warn("episode collector: rejected {} from unknown namespace '{}'", what, ns);
    return false;
  }
  return true;
}

bool EpisodeCollector::already_trained(const Key& key) {
  const auto it = resume_.find(key.source_key());
  if (it == resume_.end() || key.episode_id > it->second) return false;
  ++stats_.already_trained;
  if (resume_logged_.insert(key.source_key()).second) {
    spdlog::info(
        "episode collector: {} (source {}): skipping its re-delivered episodes up to {}, learned from before the "
        "resume",
        key.ns, key.source, it->second);
  }
  return true;
}

void EpisodeCollector::on_step(EpisodeStepMsg& step, const std::string& source) {
  const std::string ns = step.twin_ns().to_string();
  if (!namespace_ok(ns, "step")) return;
  const Key key{ns, source, step.episode_id()};
  if (already_trained(key)) return;
  take_back(key, step.step(), false);
  if (done_.count(key) != 0) {
    ++stats_.duplicate_steps;
    if (late_logged_.insert(key.source_key()).second) {
      spdlog::warn(
          "episode collector: {} episode {} step {} arrived after the episode was done with (a set re-matched after "
          "an outage re-sends its history; further ones from source {} counted, not logged)",
          key.ns, key.episode_id, step.step(), key.source);
    }
    return;
  }
  if (const std::string why = check(step); !why.empty()) {
    ++stats_.malformed;
    spdlog::warn("episode collector: rejected {} episode {} step {}: {}", key.ns, key.episode_id, step.step(), why);
    return;
  }
  Pending& p = pending_[key];
  if (p.corrupt) {  // to be dropped (counted at its first gap) once its last step is here
    p.seen_to = std::max(p.seen_to, step.step() + 1);
    touched_.push_back(key);
    return;
  }
  const std::uint64_t expected = p.steps.size();
  if (step.step() < expected) {
    ++stats_.duplicate_steps;
    spdlog::warn("episode collector: {} episode {}: duplicate step {} (next expected {})", key.ns, key.episode_id,
                 step.step(), expected);
    return;
  }
  if (step.step() > expected) {
    stats_.missing_steps += step.step() - expected;
    p.corrupt = true;
    p.seen_to = step.step() + 1;
    spdlog::warn("episode collector: {} episode {}: steps {}..{} missing", key.ns, key.episode_id, expected,
                 step.step() - 1);
    // Reconsider it now: its FINISHED event may have come in an earlier poll (events and steps are
    // separate topics), and this step may be its last.
    touched_.push_back(key);
    return;
  }
  p.steps.push_back(std::move(step));
  ++stats_.steps_accepted;
  touched_.push_back(key);
}

void EpisodeCollector::on_event(const EpisodeEventMsg& event, const std::string& source) {
  const std::string ns = event.twin_ns().to_string();
  if (!namespace_ok(ns, "episode event")) return;
  const Key key{ns, source, event.episode_id()};
  if (already_trained(key)) return;
  take_back(key, 0, event.kind() == msg::EPISODE_FINISHED);
  if (done_.count(key) != 0) {
    ++stats_.duplicate_steps;  // a repeat, as a step after the end is
    if (late_logged_.insert(key.source_key()).second) {
      spdlog::warn("episode collector: {} episode {}: event after the episode was done with (source {})", key.ns,
                   key.episode_id, key.source);
    }
    return;
  }
  if (event.kind() == msg::EPISODE_STARTED) {
    // A new participant flying under this namespace: the set restarted, and what its old
    // participant left unfinished will never finish.
    auto [it, fresh] = source_of_ns_.try_emplace(ns, source);
    if (!fresh && it->second != source) {
      // Back to a source seen before: two live participants fly under one namespace (a set's
      // participant never comes back after a restart). Each start then drops the other's.
      if (!sources_of_ns_[ns].insert(source).second && shared_ns_logged_.insert(ns).second) {
        spdlog::error(
            "episode collector: two live twin sets use namespace '{}' (sources {} and {}): give each its own; "
            "their unfinished episodes drop each other's",
            ns, it->second, source);
      }
      drop_partial(ns, "", source, "the set restarted (a new participant started an episode)");
      std::erase_if(left_, [&](const auto& kv) { return kv.first.ns == ns && kv.first.source != source; });
      it->second = source;
    }
    sources_of_ns_[ns].insert(source);
  }
  Pending& p = pending_[key];
  if (event.kind() == msg::EPISODE_STARTED && !p.started) {
    p.started = event;
  } else if (event.kind() == msg::EPISODE_FINISHED && !p.finished) {
    p.finished = event;
  } else {
    ++stats_.malformed;
    spdlog::warn("episode collector: {} episode {}: unexpected or repeated event kind {}", key.ns, key.episode_id,
                 static_cast<int>(event.kind()));
    return;
  }
  touched_.push_back(key);
}

void EpisodeCollector::finish(const Key& key) {
  done_.insert(key);
  std::uint64_t& cursor = cursors_[key.source_key()];
  cursor = std::max(cursor, key.episode_id);
  pending_.erase(key);
}

void EpisodeCollector::drop_partial(const std::string& ns, const std::string& gone, const std::string& newer,
                                    const char* why) {
  std::vector<Key> dropped;
  for (const auto& [key, p] : pending_) {
    // A restart: an old episode whose end is here still completes (or not) on its own steps. A
    // source that left sends nothing more: whatever it left pending is incomplete for good.
    if (p.finished && gone.empty()) continue;
    if (!ns.empty() && key.ns != ns) continue;
    if (!gone.empty() && key.source != gone) continue;
    if (!newer.empty() && key.source == newer) continue;
    dropped.push_back(key);
  }
  for (const Key& key : dropped) {
    ++stats_.partial_episodes;
    spdlog::warn("episode collector: {} episode {} (source {}) dropped after {} steps: {}", key.ns, key.episode_id,
                 key.source, pending_[key].steps.size(), why);
    if (!gone.empty()) left_[key] = std::move(pending_[key]);
    finish(key);
  }
}

void EpisodeCollector::take_back(const Key& key, std::uint64_t step, bool finished_event) {
  auto it = left_.find(key);
  if (it == left_.end() || it->second.corrupt) return;
  if (!finished_event && step != it->second.steps.size()) return;  // only its next step, or its end
  spdlog::info(
      "episode collector: {} episode {} (source {}) taken back after {} steps: its participant was not gone, only "
      "silent past its lease",
      key.ns, key.episode_id, key.source, it->second.steps.size());
  done_.erase(key);
  pending_[key] = std::move(it->second);
  left_.erase(it);
  --stats_.partial_episodes;
  ++stats_.partial_episodes_taken_back;
}

void EpisodeCollector::try_complete(const Key& key, std::vector<CollectedEpisode>& out) {
  auto it = pending_.find(key);
  if (it == pending_.end() || !it->second.finished || !it->second.started) return;
  Pending& p = it->second;
  const std::uint64_t n = p.finished->step_count();
  if (!p.corrupt && p.steps.size() < n) return;  // the last steps are still on their way
  // With a gap: dropped once its last step is here too (steps arrive in order, so none of it comes
  // later to be taken for a repeat); one whose last steps never come goes when its source leaves.
  if (p.corrupt && p.seen_to < n) return;
  if (p.corrupt || p.steps.size() != n) {
    ++stats_.incomplete_episodes;
    spdlog::warn("episode collector: {} episode {} dropped: {} steps received, {} announced{}", key.ns, key.episode_id,
                 p.steps.size(), n, p.corrupt ? ", with gaps" : "");
  } else {
    CollectedEpisode e;
    e.twin_ns = key.ns;
    e.source = key.source;
    e.episode_id = key.episode_id;
    e.started = std::move(*p.started);
    e.finished = std::move(*p.finished);
    e.steps = std::move(p.steps);
    out.push_back(std::move(e));
    ++stats_.episodes_completed;
  }
  finish(key);
}

std::vector<CollectedEpisode> EpisodeCollector::poll(std::chrono::nanoseconds timeout) {
  std::vector<CollectedEpisode> out;
  (void)waiter_.wait(timeout);
  steps_.events_condition().set_trigger_value(false);
  // Taken before the samples: a writer that left before this poll wrote everything it will
  // write, and that is all in the reader now.
  const auto gone = steps_.take_unmatched_writers();
  touched_.clear();
  eprosima::fastdds::dds::SampleInfo info;
  EpisodeStepMsg step;
  while (steps_.take(step, &info) == TakeResult::kSample) {
    on_step(step, source_id(info.sample_identity.writer_guid().guidPrefix));
  }
  EpisodeEventMsg event;
  while (events_.take(event, &info) == TakeResult::kSample) {
    on_event(event, source_id(info.sample_identity.writer_guid().guidPrefix));
  }
  for (const auto& key : touched_) try_complete(key, out);
  for (const auto& prefix : gone) {
    drop_partial("", source_id(prefix), "", "its participant left (killed, or its DDS lease expired)");
  }
  return out;
}

std::uint64_t observation_seed_of_episode(std::uint64_t episode_seed) {
  return episode_seed ^ 0x6f62736572766564ULL;  // "observed"
}

}  // namespace perch::twin
