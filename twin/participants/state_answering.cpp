#include "twin/participants/state_answering.h"

#include <chrono>
#include <optional>
#include <string>
#include <utility>

#include <spdlog/spdlog.h>

namespace perch::twin {

int answer_states(DdsWaiter& waiter, std::deque<DroneStateMsg>& pending, bool lockstep, ShutdownSignal& shutdown,
                  const std::function<void()>& drain, const std::function<int(const DroneStateMsg&)>& answer,
                  const std::function<void(const DroneStateMsg&)>& resend) {
  // Lockstep: the newest (episode, step) passed to `answer`. A state of that episode at or before
  // that step is a repeat; a state of an older episode still goes to `answer` (which rejects it)
  // and leaves the mark where it is.
  std::optional<std::pair<std::uint64_t, std::uint64_t>> newest;
  while (!shutdown.requested()) {
    (void)waiter.wait(std::chrono::seconds(1));
    drain();
    if (!lockstep && pending.size() > 1) pending.erase(pending.begin(), pending.end() - 1);  // the newest only
    while (!pending.empty() && !shutdown.requested()) {
      const DroneStateMsg& s = pending.front();
      const std::pair<std::uint64_t, std::uint64_t> key{s.episode_id(), s.step()};
      int rc = 0;
      const bool restart = newest && key.second == 0 &&
                           ((key.first == newest->first && newest->second > 0) || key.first < newest->first);
      if (lockstep && newest && key.first == newest->first && key.second <= newest->second && !restart) {
        resend(s);
      } else {
        rc = answer(s);
        if (!newest || key > *newest || restart) newest = key;
      }
      pending.pop_front();
      if (rc != 0) return rc;
    }
  }
  return shutdown.signal_number() == 0 ? 0 : 128 + shutdown.signal_number();
}

EpisodeChange follow_episode(const DroneStateMsg& s, FollowedEpisode& followed, bool lockstep, RejectLog& log) {
  const std::uint64_t episode = s.episode_id(), step = s.step();
  if (episode == followed.id) {
    const bool restarted = step < followed.step && (!lockstep || step == 0);
    if (restarted) {
      spdlog::info("{}: episode {} again from step {} (after step {}): a restarted twin; starting it afresh", log.who(),
                   episode, step, followed.step);
    }
    if (restarted || step > followed.step) followed.step = step;
    return restarted ? EpisodeChange::kNew : EpisodeChange::kSame;
  }
  if (episode < followed.id && step == 0) {
    // A twin restarted during a later episode: its episode 1 (or any earlier id) starts at 0.
    spdlog::info("{}: episode {} from step 0 after episode {}: a restarted twin; following it", log.who(), episode,
                 followed.id);
  } else if (episode < followed.id) {
    log.reject("drone_state of old episode " + std::to_string(episode));
    return EpisodeChange::kOld;
  }
  followed = {episode, step};
  return EpisodeChange::kNew;
}

}  // namespace perch::twin
