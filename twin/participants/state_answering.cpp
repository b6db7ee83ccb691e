#include "twin/participants/state_answering.h"

#include <chrono>
#include <optional>
#include <string>
#include <utility>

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
      if (lockstep && newest && key.first == newest->first && key.second <= newest->second) {
        resend(s);
      } else {
        rc = answer(s);
        if (!newest || key > *newest) newest = key;
      }
      pending.pop_front();
      if (rc != 0) return rc;
    }
  }
  return shutdown.signal_number() == 0 ? 0 : 128 + shutdown.signal_number();
}

EpisodeChange follow_episode(std::uint64_t state_episode, std::uint64_t& running, RejectLog& log) {
  if (state_episode == running) return EpisodeChange::kSame;
  if (state_episode < running) {
    log.reject("drone_state of old episode " + std::to_string(state_episode));
    return EpisodeChange::kOld;
  }
  running = state_episode;
  return EpisodeChange::kNew;
}

}  // namespace perch::twin
