#include "twin/participants/twin_episode_stream.h"

#include <chrono>

#include <spdlog/spdlog.h>

namespace perch::twin {

TwinEpisodeStream::TwinEpisodeStream(int domain_id, const std::string& ns)
    : ns_(ns), dds_({domain_id, "perch_twin_" + ns + "_stream", "twin"}), writer_(dds_, ns) {}

void TwinEpisodeStream::start(std::uint64_t episode_id, std::uint64_t seed, const physics::DynamicsParams& mu,
                              const perch_msgs::msg::dds_::LandingGoal_& goal) {
  if (!writer_.publish_start(episode_id, seed, physics::DynamicsParams::names(), mu.to_vector(), &goal)) {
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

void TwinEpisodeStream::flush() {
  if (writer_.matched_trainers() > 0 && !writer_.wait_delivered(std::chrono::milliseconds(5000))) {
    spdlog::warn("twin {}: episode stream not acknowledged by every trainer within 5 s", ns_);
  }
}

}  // namespace perch::twin
