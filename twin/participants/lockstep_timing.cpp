#include "twin/participants/lockstep_timing.h"

#include <algorithm>

#include <spdlog/spdlog.h>

namespace perch::twin {

void log_lockstep_timing(const std::string& ns, const std::vector<float>& rtt_us, std::chrono::steady_clock::duration wall) {
  if (rtt_us.empty()) return;
  std::vector<float> sorted = rtt_us;
  std::sort(sorted.begin(), sorted.end());
  const auto pct = [&](double q) { return sorted[static_cast<std::size_t>(q * static_cast<double>(sorted.size() - 1))]; };
  const double seconds = std::chrono::duration<double>(wall).count();
  spdlog::info("twin {}: lockstep timing: steps={} wall_s={:.4f} steps_per_s={:.1f} rtt_p50_us={:.2f} rtt_p99_us={:.2f}",
               ns, rtt_us.size(), seconds, static_cast<double>(rtt_us.size()) / seconds, pct(0.50), pct(0.99));
}

}  // namespace perch::twin
