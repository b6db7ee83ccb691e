#include "twin/participants/twin_episode_stream.h"

#include <algorithm>
#include <chrono>
#include <thread>

#include <spdlog/spdlog.h>

namespace perch::twin {

TwinEpisodeStream::TwinEpisodeStream(int domain_id, const std::string& ns)
    : ns_(ns), dds_({domain_id, "perch_twin_" + ns + "_stream", "twin"}), writer_(dds_, ns) {}

void TwinEpisodeStream::start(std::uint64_t episode_id, std::uint64_t seed, const physics::DynamicsParams& mu,
                              const perch_msgs::msg::dds_::LandingGoal_& goal, bool perch_commit,
                              std::uint64_t observation_seed) {
  if (!writer_.publish_start(episode_id, seed, physics::DynamicsParams::names(), mu.to_vector(), &goal, perch_commit,
                             observation_seed)) {
    spdlog::warn("twin {}: episode {} start event not published", ns_, episode_id);
  }
}

void TwinEpisodeStream::step(const DroneStateMsg& state, const Eigen::VectorXd& rotor_command,
                             const RotorCommandMsg* cmd) {
  to_step_msg(state, rotor_command, cmd, step_msg_);
  if (!writer_.publish_step(step_msg_)) {
    spdlog::warn("twin {}: episode {} step {} not streamed", ns_, step_msg_.episode_id(), step_msg_.step());
  }
}

void TwinEpisodeStream::end(std::uint64_t episode_id, std::uint64_t step_count, const std::string& outcome,
                            const physics::JudgeReport& judge) {
  EpisodeEventMsg e = end_event(step_count, outcome, judge);
  e.episode_id(episode_id);
  if (!writer_.publish_end(e)) spdlog::warn("twin {}: episode {} end event not published", ns_, episode_id);
}

void TwinEpisodeStream::flush(int expected_trainers) {
  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + std::chrono::seconds(5);
  // A trainer the set expects but that is away at the end (stopped or restarting past its lease,
  // so unmatched) gets the time too: matched again, it is sent the history. And delivery counts
  // only while the trainers are still matched: one whose lease expires during the wait leaves
  // nothing to wait for, which is not delivery.
  const int want = std::max(expected_trainers, writer_.matched_trainers() > 0 ? 1 : 0);
  if (want == 0) return;
  while (Clock::now() < deadline) {
    if (writer_.matched_trainers() < want) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      continue;
    }
    const auto slice = std::min<Clock::duration>(std::chrono::milliseconds(200), deadline - Clock::now());
    if (writer_.wait_delivered(std::chrono::duration_cast<std::chrono::milliseconds>(slice)) &&
        writer_.matched_trainers() >= want) {
      return;
    }
  }
  spdlog::warn("twin {}: episode stream not acknowledged by {} trainer(s) within 5 s ({} matched at the end)", ns_,
               want, writer_.matched_trainers());
}

}  // namespace perch::twin
