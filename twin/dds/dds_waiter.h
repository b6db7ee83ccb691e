#pragma once
// Blocking waits for participants: a Fast DDS WaitSet over reader conditions, endpoint events and
// a shutdown guard condition (style.md §9: shut down through a guard condition, never work in a
// signal handler). SIGINT/SIGTERM are blocked in every thread and received by one thread with
// sigwait(), which only triggers the guard condition.

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>

namespace perch::twin {

/// Turns SIGINT/SIGTERM into a guard condition. Construct it first in a participant's command,
/// before any DDS entity exists, so that every thread inherits the blocked signal mask. One per
/// process at a time.
class ShutdownSignal {
 public:
  ShutdownSignal();
  ~ShutdownSignal();
  ShutdownSignal(const ShutdownSignal&) = delete;
  ShutdownSignal& operator=(const ShutdownSignal&) = delete;

  /// Triggered by a signal or by request().
  [[nodiscard]] eprosima::fastdds::dds::GuardCondition& condition() { return condition_; }
  [[nodiscard]] bool requested() const { return requested_.load(); }
  /// The signal that ended the process (0 if none: request() or still running).
  [[nodiscard]] int signal_number() const { return signal_.load(); }
  /// Asks for shutdown from the program itself (e.g. a TwinControl SHUTDOWN).
  void request();
  /// Becomes readable once shutdown is requested: for poll()-based loops (perch launch).
  [[nodiscard]] int wake_fd() const { return wake_pipe_[0]; }

 private:
  int wake_pipe_[2] = {-1, -1};
  eprosima::fastdds::dds::GuardCondition condition_;
  std::atomic<bool> requested_{false};
  std::atomic<int> signal_{0};
  std::thread waiter_;
};

/// Unblocks the signals ShutdownSignal blocks; call in a forked child before exec.
void unblock_shutdown_signals();

/// `seconds` from now on the steady clock (a participant's timeout option as a deadline).
[[nodiscard]] inline std::chrono::steady_clock::time_point deadline_in(double seconds) {
  return std::chrono::steady_clock::now() +
         std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(seconds));
}

/// How DdsWaiter::wait_until ended.
enum class WaitOutcome { kReady, kTimeout, kShutdown };

/// A WaitSet with the conditions a participant's loop waits on.
class DdsWaiter {
 public:
  DdsWaiter() = default;
  ~DdsWaiter();
  DdsWaiter(const DdsWaiter&) = delete;
  DdsWaiter& operator=(const DdsWaiter&) = delete;

  /// Attaches a condition (throws if DDS refuses). Detached again on destruction.
  void attach(eprosima::fastdds::dds::Condition& condition);
  /// Blocks until one attached condition triggers or `timeout` passes. Returns false on timeout.
  [[nodiscard]] bool wait(std::chrono::nanoseconds timeout);

  /// Blocks until `ready()` holds (kReady), `deadline` passes (kTimeout) or shutdown is requested
  /// (kShutdown), in that order of precedence at each check. After every wake-up of the WaitSet it
  /// calls `drain()` (take what arrived, reset guard conditions that only wake) before asking
  /// `ready()` again. Attach the conditions that can make `ready()` true, and the shutdown
  /// condition, or the wait lasts until the deadline.
  template <class Ready, class Drain>
  [[nodiscard]] WaitOutcome wait_until(Ready&& ready, Drain&& drain, std::chrono::steady_clock::time_point deadline,
                                       const ShutdownSignal& shutdown) {
    for (;;) {
      if (ready()) return WaitOutcome::kReady;
      if (shutdown.requested()) return WaitOutcome::kShutdown;
      const auto now = std::chrono::steady_clock::now();
      if (now >= deadline) return WaitOutcome::kTimeout;
      (void)wait(deadline - now);
      drain();
    }
  }

 private:
  eprosima::fastdds::dds::WaitSet waitset_;
  std::vector<eprosima::fastdds::dds::Condition*> attached_;
  eprosima::fastdds::dds::ConditionSeq active_;
};

}  // namespace perch::twin
