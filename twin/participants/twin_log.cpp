#include "twin/participants/twin_log.h"

#include <algorithm>

#include <spdlog/spdlog.h>

namespace perch::twin {

void log_lockstep_timing(const std::string& ns, const std::vector<float>& rtt_us,
                         std::chrono::steady_clock::duration wall) {
  if (rtt_us.empty()) return;
  std::vector<float> sorted = rtt_us;
  std::sort(sorted.begin(), sorted.end());
  const auto pct = [&](double q) {
    return sorted[static_cast<std::size_t>(q * static_cast<double>(sorted.size() - 1))];
  };
  const double seconds = std::chrono::duration<double>(wall).count();
  spdlog::info(
      "twin {}: lockstep timing: steps={} wall_s={:.4f} steps_per_s={:.1f} rtt_p50_us={:.2f} rtt_p99_us={:.2f} "
      "rtt_max_us={:.0f}",
      ns, rtt_us.size(), seconds, static_cast<double>(rtt_us.size()) / seconds, pct(0.50), pct(0.99), sorted.back());
}

void log_episode_end(const std::string& ns, std::uint64_t episode_id, const physics::Twin& twin,
                     const std::string& outcome) {
  const physics::JudgeReport& j = twin.judge();
  spdlog::info("twin {}: episode {} finished after {} steps ({:.3f} s): {} ({}), touchdown {:.3f} m/s, tilt {:.3f} rad",
               ns, episode_id, twin.step_index(), twin.time_s(), outcome, j.detail, j.touchdown_speed_mps,
               j.tilt_error_rad);
  const physics::RigidBodyState& s = twin.state();
  spdlog::info(
      "twin {}: episode {} final state p {:a} {:a} {:a} v {:a} {:a} {:a} q {:a} {:a} {:a} {:a} w {:a} {:a} {:a}", ns,
      episode_id, s.p_WB_W.x(), s.p_WB_W.y(), s.p_WB_W.z(), s.v_WB_W.x(), s.v_WB_W.y(), s.v_WB_W.z(), s.q_WB.w(),
      s.q_WB.x(), s.q_WB.y(), s.q_WB.z(), s.w_WB_B.x(), s.w_WB_B.y(), s.w_WB_B.z());
}

}  // namespace perch::twin
