#include "twin/app/child_process.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <stdexcept>
#include <thread>

#include "twin/dds/dds_waiter.h"

namespace perch::twin {

std::string self_executable() {
  char buf[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) throw std::runtime_error("cannot find the perch executable (/proc/self/exe)");
  return std::string(buf, static_cast<std::size_t>(n));
}

namespace {

int exit_code_of(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

}  // namespace

ChildProcess::ChildProcess(std::vector<std::string> argv) : argv_(std::move(argv)) {
  if (argv_.empty()) throw std::runtime_error("child process: empty command line");
  int fds[2];
  if (pipe(fds) != 0) throw std::runtime_error("child process " + argv_[0] + ": pipe failed");
  std::vector<char*> args;
  for (auto& a : argv_) args.push_back(a.data());
  args.push_back(nullptr);
  pid_ = fork();
  if (pid_ < 0) {
    close(fds[0]);
    close(fds[1]);
    throw std::runtime_error("child process " + argv_[0] + ": fork failed");
  }
  if (pid_ == 0) {
    // Child: only async-signal-safe calls until exec.
    unblock_shutdown_signals();
    dup2(fds[1], STDOUT_FILENO);
    dup2(fds[1], STDERR_FILENO);
    close(fds[0]);
    close(fds[1]);
    execv(args[0], args.data());
    _exit(127);
  }
  close(fds[1]);
  out_fd_ = fds[0];
  fcntl(out_fd_, F_SETFD, FD_CLOEXEC);
  fcntl(out_fd_, F_SETFL, fcntl(out_fd_, F_GETFL) | O_NONBLOCK);
}

ChildProcess::~ChildProcess() {
  if (!exit_code_) (void)terminate(std::chrono::milliseconds(1000));
  if (out_fd_ >= 0) close(out_fd_);
}

bool ChildProcess::read_output(std::string& buffer) {
  if (out_fd_ < 0) return false;
  char chunk[4096];
  for (;;) {
    const ssize_t n = read(out_fd_, chunk, sizeof chunk);
    if (n > 0) {
      buffer.append(chunk, static_cast<std::size_t>(n));
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EINTR)) return true;
    close(out_fd_);
    out_fd_ = -1;
    return false;
  }
}

std::string ChildProcess::drain_output() {
  std::string out;
  while (out_fd_ >= 0) {
    pollfd p{out_fd_, POLLIN, 0};
    if (::poll(&p, 1, 1000) <= 0) break;
    if (!read_output(out)) break;
  }
  return out;
}

std::optional<int> ChildProcess::poll() {
  if (exit_code_) return exit_code_;
  int status = 0;
  const pid_t r = waitpid(pid_, &status, WNOHANG);
  if (r == pid_) exit_code_ = exit_code_of(status);
  return exit_code_;
}

std::optional<int> ChildProcess::wait_for(std::chrono::milliseconds timeout) {
  // Children here end within seconds; a 5 ms poll on waitpid keeps this simple and bounded.
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!poll()) {
    if (std::chrono::steady_clock::now() >= deadline) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return exit_code_;
}

int ChildProcess::terminate(std::chrono::milliseconds grace) {
  if (poll()) return *exit_code_;
  ::kill(pid_, SIGTERM);
  if (wait_for(grace)) return *exit_code_;
  return kill_now();
}

int ChildProcess::kill_now() {
  if (poll()) return *exit_code_;
  ::kill(pid_, SIGKILL);
  int status = 0;
  waitpid(pid_, &status, 0);
  exit_code_ = exit_code_of(status);
  return *exit_code_;
}

}  // namespace perch::twin
