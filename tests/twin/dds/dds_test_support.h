#pragma once
// Helpers for the DDS tests: a random domain id per test process (0–232, so parallel ctest runs
// never cross-talk) and waiting on a condition with a deadline.
#include <chrono>
#include <functional>
#include <random>
#include <thread>

namespace perch::twin::test {

/// A domain id drawn once per process from the OS entropy source, in 1..232.
inline int test_domain_id() {
  static const int id = [] {
    std::random_device rd;
    return std::uniform_int_distribution<int>(1, 232)(rd);
  }();
  return id;
}

/// Polls `done` every millisecond until it holds or `timeout` passes (test code only: the
/// participants themselves never poll).
inline bool eventually(const std::function<bool()>& done, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

}  // namespace perch::twin::test
