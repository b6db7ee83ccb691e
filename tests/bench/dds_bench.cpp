// DDS benchmarks (design.md §9):
//   BM_InProcessStep     — baseline: one physics step + controller update in one process
//                          (control/closed_loop.h), no DDS;
//   BM_DdsPingPong       — baseline: a raw DDS ping-pong of the same two message types with the
//                          same QoS between two processes (what transport + QoS cost here);
//   BM_FutexPingPong     — floor: two processes waking each other through a futex in shared
//                          memory (one wake-up per direction, no middleware): what this machine's
//                          scheduler and system calls allow at all;
//   BM_DdsLockstepStep   — physics steps/s through `perch twin` ↔ `perch control` in separate
//                          processes under lockstep (the twin measures the state→command round
//                          trip of every step and prints it; parsed here);
//   BM_DdsLockstepStep/secure:1 — the same with DDS Security on both participants (issue 17:
//                          authenticated, access-controlled, rotor commands and states
//                          AES-GCM encrypted; a fresh `perch security init` directory).
// A summary after the table gives lockstep vs ping-pong and vs in-process, and secure vs plain.
//
//   build/tests/bench/dds_bench
//   build/tests/bench/dds_bench --benchmark_filter=Lockstep
//
// The ping-pong peer is this binary itself, re-executed with --echo <domain> (it has its own
// main for that reason).
#include <linux/futex.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <new>
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "control/closed_loop.h"
#include "perch_msgs/DroneStatePubSubTypes.h"
#include "perch_msgs/RotorCommandPubSubTypes.h"
#include "twin/app/child_process.h"
#include "twin/dds/dds_endpoint.h"
#include "twin/dds/dds_names.h"
#include "twin/dds/dds_waiter.h"
#include "twin/participants/twin_participant.h"
#include "twin/security/security_store.h"

namespace {

using namespace std::chrono_literals;
namespace control = perch::control;
namespace physics = perch::physics;
using perch::twin::DdsParticipant;
using perch::twin::DdsReader;
using perch::twin::DdsWaiter;
using perch::twin::DdsWriter;
using perch::twin::TakeResult;
using StatePST = perch_msgs::msg::dds_::DroneState_PubSubType;
using CommandPST = perch_msgs::msg::dds_::RotorCommand_PubSubType;

constexpr const char* kNs = "bench";

// Rates measured in this run, for the summary printed after the table.
double g_pingpong_rate = 0, g_lockstep_rate = 0, g_inprocess_rate = 0, g_futex_rate = 0;
double g_secure_lockstep_rate = 0, g_lockstep_rtt_p50 = 0, g_secure_lockstep_rtt_p50 = 0;

// The echo peer: answers every DroneState_ of step k with a RotorCommand_ of step k, until a
// state with step == UINT64_MAX arrives.
int run_echo(int domain) {
  DdsParticipant participant({domain, "perch_bench_echo"});
  DdsReader<StatePST> states(participant, perch::twin::set_topic(kNs, "drone_state"), "flight_reader");
  DdsWriter<CommandPST> commands(participant, perch::twin::set_topic(kNs, "rotor_command"), "flight_writer");
  DdsWaiter waiter;
  waiter.attach(states.data_condition());
  perch_msgs::msg::dds_::DroneState_ state;
  perch_msgs::msg::dds_::RotorCommand_ command;
  command.rotor_speed_radps({400.0, 400.0, 400.0, 400.0});
  for (;;) {
    if (!waiter.wait(10s)) return 2;
    for (TakeResult r; (r = states.take(state)) == TakeResult::kSample;) {
      if (state.step() == UINT64_MAX) return 0;
      command.episode_id(state.episode_id());
      command.step(state.step());
      if (!commands.write(command)) return 3;
    }
  }
}

pid_t spawn_self(const std::vector<std::string>& args) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv;
    std::string self = "/proc/self/exe";
    argv.push_back(self.data());
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv("/proc/self/exe", argv.data());
    _exit(127);
  }
  return pid;
}

int random_domain() {
  std::random_device rd;
  return static_cast<int>(std::uniform_int_distribution<int>(100, 232)(rd));
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

// Baseline: a raw ping-pong of the same two types with the same QoS profiles.
void BM_DdsPingPong(benchmark::State& bench) {
  const int domain = random_domain();
  const pid_t echo = spawn_self({"--echo", std::to_string(domain)});
  std::vector<double> rtt_us;
  {
    DdsParticipant participant({domain, "perch_bench_ping"});
    DdsWriter<StatePST> states(participant, perch::twin::set_topic(kNs, "drone_state"), "flight_writer");
    DdsReader<CommandPST> commands(participant, perch::twin::set_topic(kNs, "rotor_command"), "flight_reader");
    // Discovery on its own WaitSet: the events condition stays triggered after the last match
    // or liveliness change, and on the measuring WaitSet it would turn every wait into a spin.
    {
      DdsWaiter discovery;
      discovery.attach(commands.events_condition());
      discovery.attach(states.events_condition());
      const auto deadline = std::chrono::steady_clock::now() + 10s;
      while ((states.matched_readers() < 1 || commands.matched_writers() < 1) &&
             std::chrono::steady_clock::now() < deadline) {
        commands.events_condition().set_trigger_value(false);
        states.events_condition().set_trigger_value(false);
        (void)discovery.wait(100ms);
      }
    }
    DdsWaiter waiter;
    waiter.attach(commands.data_condition());
    if (states.matched_readers() < 1 || commands.matched_writers() < 1) {
      bench.SkipWithError("echo peer not discovered within 10 s");
    }
    perch_msgs::msg::dds_::DroneState_ state;
    state.rotor_speed_radps({400.0, 400.0, 400.0, 400.0});
    perch_msgs::msg::dds_::RotorCommand_ command;
    // Handshake, not timed: step 0 is written again every 50 ms until its answer arrives. Both
    // participants start together here, and Fast DDS 2.9 sometimes never delivers a sample
    // written just after matching (seen in 1 start of 3 without this, with data sharing; the twin
    // re-sends its goal and state 0 for the same reason, docs/dds.md). Late duplicate answers to
    // step 0 are skipped below (their step is not k).
    bool answered = false;
    for (int tries = 0; tries < 40 && !answered; ++tries) {
      state.step(0);
      (void)states.write(state);
      const auto until = std::chrono::steady_clock::now() + 50ms;
      for (auto now = std::chrono::steady_clock::now(); !answered && now < until && waiter.wait(until - now);
           now = std::chrono::steady_clock::now()) {
        for (TakeResult r; (r = commands.take(command)) == TakeResult::kSample;) answered |= command.step() == 0;
      }
    }
    if (!answered) bench.SkipWithError("echo peer did not answer step 0 within 2 s");
    std::uint64_t k = 1;
    rtt_us.reserve(1 << 20);
    for (auto _ : bench) {
      state.step(k);
      const auto t0 = std::chrono::steady_clock::now();
      if (!states.write(state)) {
        bench.SkipWithError("write failed");
        break;
      }
      bool got = false;
      while (!got) {
        if (!waiter.wait(2s)) break;
        for (TakeResult r; (r = commands.take(command)) == TakeResult::kSample;) got = command.step() == k;
      }
      if (!got) {
        // Say where it stopped and whether the answer is there after all (a missed wake-up).
        const bool late = commands.take(command) == TakeResult::kSample;
        const std::string why = "no answer to step " + std::to_string(k) + " within 2 s (" +
                                (late ? "it is there now: missed wake-up" : "none taken") + "; matched " +
                                std::to_string(states.matched_readers()) + " readers, " +
                                std::to_string(commands.matched_writers()) + " writers)";
        bench.SkipWithError(why.c_str());
        break;
      }
      rtt_us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
      ++k;
    }
    state.step(UINT64_MAX);
    (void)states.write(state);
    (void)states.raw().wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
  }
  // The echo ends on the stop sample; if it was lost, do not wait for its 10 s timeout.
  int status = 0;
  for (int i = 0; i < 200 && waitpid(echo, &status, WNOHANG) == 0; ++i) usleep(10000);
  if (waitpid(echo, &status, WNOHANG) == 0) {
    kill(echo, SIGKILL);
    waitpid(echo, &status, 0);
  }
  bench.counters["steps_per_s"] = benchmark::Counter(static_cast<double>(rtt_us.size()), benchmark::Counter::kIsRate);
  double total_us = 0;
  for (double v : rtt_us) total_us += v;
  if (!rtt_us.empty()) g_pingpong_rate = 1e6 * static_cast<double>(rtt_us.size()) / total_us;
  bench.counters["rtt_p50_us"] = percentile(rtt_us, 0.50);
  bench.counters["rtt_p99_us"] = percentile(rtt_us, 0.99);
}
BENCHMARK(BM_DdsPingPong)->Unit(benchmark::kMicrosecond)->MinTime(2.0)->UseRealTime();

long futex(std::atomic<std::uint32_t>* word, int op, std::uint32_t value) {
  return syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(word), op, value, nullptr, nullptr, 0);
}

// Floor: the ping-pong with no middleware. The parent writes k to word 0 and wakes the child,
// which answers k in word 1; each side sleeps in FUTEX_WAIT until its word changes.
void BM_FutexPingPong(benchmark::State& bench) {
  static_assert(sizeof(std::atomic<std::uint32_t>) == sizeof(std::uint32_t));
  void* page = mmap(nullptr, 4096, PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
  if (page == MAP_FAILED) {
    bench.SkipWithError("mmap failed");
    return;
  }
  auto* words = new (page) std::atomic<std::uint32_t>[2] {};
  const auto wait_for = [](std::atomic<std::uint32_t>& w, std::uint32_t v) {
    for (std::uint32_t seen; (seen = w.load()) != v;) (void)futex(&w, FUTEX_WAIT, seen);
  };
  const pid_t child = fork();
  if (child == 0) {
    for (std::uint32_t k = 1;; ++k) {
      wait_for(words[0], k);
      words[1].store(k);
      (void)futex(&words[1], FUTEX_WAKE, 1);
    }
  }
  std::vector<double> rtt_us;
  rtt_us.reserve(1 << 20);
  std::uint32_t k = 0;
  for (auto _ : bench) {
    ++k;
    const auto t0 = std::chrono::steady_clock::now();
    words[0].store(k);
    (void)futex(&words[0], FUTEX_WAKE, 1);
    wait_for(words[1], k);
    rtt_us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }
  kill(child, SIGKILL);
  waitpid(child, nullptr, 0);
  munmap(page, 4096);
  double total_us = 0;
  for (double v : rtt_us) total_us += v;
  if (!rtt_us.empty()) g_futex_rate = 1e6 * static_cast<double>(rtt_us.size()) / total_us;
  bench.counters["steps_per_s"] = benchmark::Counter(static_cast<double>(rtt_us.size()), benchmark::Counter::kIsRate);
  bench.counters["rtt_p50_us"] = percentile(rtt_us, 0.50);
  bench.counters["rtt_p99_us"] = percentile(rtt_us, 0.99);
}
BENCHMARK(BM_FutexPingPong)->Unit(benchmark::kMicrosecond)->MinTime(1.0)->UseRealTime();

void BM_InProcessStep(benchmark::State& bench) {
  control::ClosedLoopOptions options;
  options.physics_steps_per_policy_step = 1;
  physics::TwinOptions twin_options;
  twin_options.time_limit_s = 1e9;
  control::ClosedLoop loop(physics::load_airframe_by_name("x500"), physics::SceneParams{},
                           control::load_controller_params_by_name("x500"), options, twin_options);
  physics::RigidBodyState s0;
  s0.p_WB_W = {0.0, 0.0, 2.5};
  loop.reset(s0);
  control::PositionSetpoint sp;
  sp.p_des_W = perch::physics::landing_point_W(loop.twin().nominal_airframe(), loop.twin().plate()) +
               Eigen::Vector3d(0.0, 0.0, 1.0);
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : bench) benchmark::DoNotOptimize(loop.step(sp));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  bench.counters["steps_per_s"] =
      benchmark::Counter(static_cast<double>(bench.iterations()), benchmark::Counter::kIsRate);
  g_inprocess_rate = static_cast<double>(bench.iterations()) / seconds;
}
BENCHMARK(BM_InProcessStep)->Unit(benchmark::kMicrosecond)->MinTime(1.0)->UseRealTime();

// Reads "key=value" from the twin's timing line.
double field(const std::string& log, const std::string& key) {
  const auto at = log.rfind(key + "=");
  if (at == std::string::npos) return 0.0;
  return std::atof(log.c_str() + at + key.size() + 1);
}

std::string perch_binary() {
  // The bench lives in <build>/tests/bench; perch in <build>/twin.
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  std::string self(buf, n > 0 ? static_cast<std::size_t>(n) : 0);
  return self.substr(0, self.rfind("/tests/bench/")) + "/perch";
}

// A security directory for the secure run, made once and removed when the program ends (its
// CA key must not stay behind in /tmp).
std::string security_dir() {
  struct Directory {
    std::filesystem::path path =
        std::filesystem::temp_directory_path() / ("perch_bench_security_" + std::to_string(getpid()));
    Directory() {
      std::filesystem::remove_all(path);
      perch::twin::security::init_store(path);
    }
    ~Directory() { std::filesystem::remove_all(path); }
  };
  static const Directory dir;
  return dir.path.string();
}

// One lockstep episode of 10 s simulated time (5,000 steps), the control participant holding a
// point 1 m above the landing point so nothing ends the episode early. Arg 1: with DDS Security.
void BM_DdsLockstepStep(benchmark::State& bench) {
  const bool secure = bench.range(0) != 0;
  const std::string domain = std::to_string(random_domain());
  const std::string perch = perch_binary();
  std::vector<std::string> control{perch, "control", "--ns", kNs, "--domain", domain, "--goal-offset", "0,0,1"};
  std::vector<std::string> twin_args{perch,        "twin", "--ns",         kNs,  "--domain",   domain,
                                     "--episodes", "1",    "--time-limit", "10", "--no-stream"};
  if (secure) {
    for (auto* args : {&control, &twin_args}) {
      args->push_back("--security");
      args->push_back(security_dir());
    }
  }
  for (auto _ : bench) {
    perch::twin::ChildProcess control_process(control);
    perch::twin::ChildProcess twin(twin_args);
    const auto rc = twin.wait_for(std::chrono::seconds(120));
    const std::string log = twin.drain_output();
    if (!rc || *rc != 0) {
      bench.SkipWithError(("perch twin failed: " + log).c_str());
      break;
    }
    const double wall = field(log, "wall_s");
    bench.SetIterationTime(wall);
    bench.counters["steps_per_s"] = field(log, "steps_per_s");
    bench.counters["rtt_p50_us"] = field(log, "rtt_p50_us");
    bench.counters["rtt_p99_us"] = field(log, "rtt_p99_us");
    (secure ? g_secure_lockstep_rate : g_lockstep_rate) = field(log, "steps_per_s");
    (secure ? g_secure_lockstep_rtt_p50 : g_lockstep_rtt_p50) = field(log, "rtt_p50_us");
  }
}
BENCHMARK(BM_DdsLockstepStep)
    ->ArgName("secure")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseManualTime();

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::strcmp(argv[1], "--echo") == 0) return run_echo(std::atoi(argv[2]));
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::printf(
      "\nsummary: lockstep %.0f steps/s; ping-pong %.0f round trips/s; futex floor %.0f round trips/s; "
      "in-process %.0f steps/s\n",
      g_lockstep_rate, g_pingpong_rate, g_futex_rate, g_inprocess_rate);
  if (g_futex_rate > 0) std::printf("ping-pong / futex floor = %.3f\n", g_pingpong_rate / g_futex_rate);
  if (g_pingpong_rate > 0) std::printf("lockstep / ping-pong = %.2f\n", g_lockstep_rate / g_pingpong_rate);
  if (g_inprocess_rate > 0) std::printf("lockstep / in-process = %.3f\n", g_lockstep_rate / g_inprocess_rate);
  if (g_lockstep_rate > 0 && g_lockstep_rtt_p50 > 0) {
    std::printf("DDS Security: lockstep secure / plain = %.3f (steps/s), RTT p50 secure / plain = %.2f\n",
                g_secure_lockstep_rate / g_lockstep_rate, g_secure_lockstep_rtt_p50 / g_lockstep_rtt_p50);
  }
  return 0;
}
