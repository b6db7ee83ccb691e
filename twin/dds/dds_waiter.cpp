#include "twin/dds/dds_waiter.h"

#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <stdexcept>

#include <fastrtps/types/TypesBase.h>

namespace perch::twin {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

namespace {

// SIGINT/SIGTERM end a participant; SIGUSR2 only wakes the sigwait thread when it is destroyed.
sigset_t shutdown_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGUSR2);
  return set;
}

}  // namespace

ShutdownSignal::ShutdownSignal() {
  if (pipe2(wake_pipe_, O_CLOEXEC) != 0) throw std::runtime_error("cannot create the shutdown wake-up pipe");
  const sigset_t set = shutdown_signals();
  if (pthread_sigmask(SIG_BLOCK, &set, nullptr) != 0) {
    throw std::runtime_error("cannot block SIGINT/SIGTERM for the shutdown thread");
  }
  waiter_ = std::thread([this, set] {
    for (;;) {
      int sig = 0;
      if (sigwait(&set, &sig) != 0) continue;
      if (sig == SIGUSR2) return;
      signal_.store(sig);
      request();
    }
  });
}

ShutdownSignal::~ShutdownSignal() {
  pthread_kill(waiter_.native_handle(), SIGUSR2);
  waiter_.join();
  close(wake_pipe_[0]);
  close(wake_pipe_[1]);
}

void ShutdownSignal::request() {
  if (!requested_.exchange(true)) {
    const char byte = 1;
    (void)!write(wake_pipe_[1], &byte, 1);
  }
  condition_.set_trigger_value(true);
}

void unblock_shutdown_signals() {
  const sigset_t set = shutdown_signals();
  pthread_sigmask(SIG_UNBLOCK, &set, nullptr);
}

DdsWaiter::~DdsWaiter() {
  for (auto* c : attached_) (void)waitset_.detach_condition(*c);
}

void DdsWaiter::attach(dds::Condition& condition) {
  if (waitset_.attach_condition(condition) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("DDS: cannot attach a condition to the WaitSet");
  }
  attached_.push_back(&condition);
}

bool DdsWaiter::wait(std::chrono::nanoseconds timeout) {
  const auto s = std::chrono::duration_cast<std::chrono::seconds>(timeout);
  const auto ns = timeout - s;
  const eprosima::fastrtps::Duration_t t(static_cast<int32_t>(s.count()), static_cast<uint32_t>(ns.count()));
  return waitset_.wait(active_, t) == ReturnCode_t::RETCODE_OK;
}

}  // namespace perch::twin
