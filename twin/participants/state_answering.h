#pragma once
// What the control and policy participants share: they answer the twin's drone states one at a
// time, in order in lockstep and only the newest in real time, and they follow the episode the
// states belong to (a state of an older episode is rejected; a newer one starts an episode).

#include <cstdint>
#include <deque>
#include <functional>

#include "twin/dds/dds_convert.h"
#include "twin/dds/dds_waiter.h"

namespace perch::twin {

/// Until shutdown or an answer returns non-zero: waits on `waiter` (1 s at most), calls `drain`
/// (which queues states into `pending`), then answers the queued states (in real time only the
/// newest one). Returns the first non-zero answer, or 0 / 128 + signal on shutdown.
///
/// In lockstep a state of the newest episode answered, at or before its newest step answered, is a repeat
/// (the twin's handshake re-sends state 0: twin_participant.cpp, wait_command): it is not answered
/// again (an answer moves the controller and the policy's recurrent window, so the episode would
/// no longer be the in-process one) but passed to `resend`, which writes the answer given to that
/// state once more if it still holds it, in case that one was lost. Step 0 of it after a later
/// step is a restarted twin's (follow_episode) and is answered. States of an older episode still
/// go to `answer` (which rejects them). Real time answers every state.
[[nodiscard]] int answer_states(DdsWaiter& waiter, std::deque<DroneStateMsg>& pending, bool lockstep,
                                ShutdownSignal& shutdown, const std::function<void()>& drain,
                                const std::function<int(const DroneStateMsg&)>& answer,
                                const std::function<void(const DroneStateMsg&)>& resend);

enum class EpisodeChange { kSame, kNew, kOld };

/// The episode a participant follows: the newest episode id seen and the newest step of it.
struct FollowedEpisode {
  std::uint64_t id = 0;
  std::uint64_t step = 0;
};

/// The episode of state `s` against the followed one: kOld (logged as rejected in `log`), kNew
/// (`followed` becomes it: the caller starts its episode), or kSame. A twin restarted beside its
/// control and policy (killed, started again: issue 19's kill campaign) numbers its episodes from
/// 1 again, so a state of the followed episode *earlier* than its newest step is a new run of it,
/// also kNew: in lockstep only step 0 (a twin starts there; the step-0 handshake's copies of state
/// 0 arrive before any later step), in real time any earlier step (states only move forward, and
/// the first one seen of a new run may be a later one); and step 0 of an *older* episode id (a
/// twin restarted during a later episode). Limits: a real-time twin restarted during episode N ≥ 2
/// whose step 0 is not the first state seen, and a restart whose ids exceed the old run's, are
/// followed only from its next episode (an id beyond the followed one is always kNew).
[[nodiscard]] EpisodeChange follow_episode(const DroneStateMsg& s, FollowedEpisode& followed, bool lockstep,
                                           RejectLog& log);

}  // namespace perch::twin
