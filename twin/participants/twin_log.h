#pragma once
// The twin participant's log lines that tools and tests read: the lockstep timing, which the DDS
// benchmark (tests/bench/dds_bench.cpp) parses (steps/s and the percentiles of the state → command
// round trip, publish of state k to the arrival of command k), and an episode's end with its exact
// (hex) final state, which the DDS-vs-in-process tests compare (policy_participant_test).

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "physics/twin.h"

namespace perch::twin {

/// Logs "twin NS: lockstep timing: steps=… wall_s=… steps_per_s=… rtt_p50_us=… rtt_p99_us=…
/// rtt_max_us=…"; nothing when `rtt_us` is empty.
void log_lockstep_timing(const std::string& ns, const std::vector<float>& rtt_us,
                         std::chrono::steady_clock::duration wall);

/// Logs "twin NS: episode N finished after … steps …: OUTCOME (…)" and "… final state p … v … q … w …"
/// with every component in hex (%a), exact.
void log_episode_end(const std::string& ns, std::uint64_t episode_id, const physics::Twin& twin,
                     const std::string& outcome);

}  // namespace perch::twin
