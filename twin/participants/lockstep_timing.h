#pragma once
// The lockstep twin's timing line, which the DDS benchmark (tests/bench/dds_bench.cpp) parses:
// steps/s and the percentiles of the state → command round trip (publish of state k to the
// arrival of command k).

#include <chrono>
#include <string>
#include <vector>

namespace perch::twin {

/// Logs "twin NS: lockstep timing: steps=… wall_s=… steps_per_s=… rtt_p50_us=… rtt_p99_us=…";
/// nothing when `rtt_us` is empty.
void log_lockstep_timing(const std::string& ns, const std::vector<float>& rtt_us, std::chrono::steady_clock::duration wall);

}  // namespace perch::twin
