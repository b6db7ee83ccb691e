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
/// In lockstep a state of the newest episode answered, at or before its newest step answered, is
/// a repeat (the twin's handshake re-sends state 0: twin_participant.cpp, wait_command): it is
/// not answered again (an answer moves the controller and the policy's recurrent window, so the
/// episode would no longer be the in-process one) but passed to `resend`, which writes the answer
/// given to that state once more if it still holds it, in case that one was lost. States of an
/// older episode still go to `answer` (which rejects them). Real time answers every state.
[[nodiscard]] int answer_states(DdsWaiter& waiter, std::deque<DroneStateMsg>& pending, bool lockstep,
                                ShutdownSignal& shutdown, const std::function<void()>& drain,
                                const std::function<int(const DroneStateMsg&)>& answer,
                                const std::function<void(const DroneStateMsg&)>& resend);

enum class EpisodeChange { kSame, kNew, kOld };

/// The episode of a state against the running one (`running`): kOld (logged as rejected in `log`),
/// kNew (`running` becomes it: the caller starts its episode), or kSame.
[[nodiscard]] EpisodeChange follow_episode(std::uint64_t state_episode, std::uint64_t& running, RejectLog& log);

}  // namespace perch::twin
