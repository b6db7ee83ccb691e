#pragma once
// A child process for `perch launch` and the cross-process tests: fork + exec with the shutdown
// signals unblocked in the child, stdout and stderr merged into one pipe the parent reads, and
// termination (SIGTERM, then SIGKILL after a grace period) on request or destruction, so no
// child outlives its owner.

#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace perch::twin {

/// The running executable's path (/proc/self/exe): how `perch` starts more of itself. Throws
/// std::runtime_error if it cannot be read.
[[nodiscard]] std::string self_executable();

class ChildProcess {
 public:
  /// Starts argv[0] (a path) with the remaining arguments. Throws std::runtime_error naming the
  /// program if fork or the pipe fails; an exec failure shows as exit code 127.
  explicit ChildProcess(std::vector<std::string> argv);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  [[nodiscard]] pid_t pid() const { return pid_; }
  /// Read end of the child's merged stdout/stderr (-1 once closed).
  [[nodiscard]] int output_fd() const { return out_fd_; }
  /// Reads what is available from the output pipe into `buffer`; false at end of file (and closes it).
  bool read_output(std::string& buffer);
  /// Reads all remaining output until the child closes it (used after the child ended).
  [[nodiscard]] std::string drain_output();

  /// Exit code if the child has ended (128 + signal when killed by one), without blocking.
  [[nodiscard]] std::optional<int> poll();
  /// Waits up to `timeout` for the child to end.
  [[nodiscard]] std::optional<int> wait_for(std::chrono::milliseconds timeout);
  /// SIGTERM, then SIGKILL if it has not ended after `grace`. Returns the exit code.
  int terminate(std::chrono::milliseconds grace = std::chrono::milliseconds(2000));
  /// SIGKILL now (a crash, for the watchdog test). Returns the exit code.
  int kill_now();

 private:
  std::vector<std::string> argv_;
  pid_t pid_ = -1;
  int out_fd_ = -1;
  std::optional<int> exit_code_;
};

}  // namespace perch::twin
