// DDS benchmarks (design.md §9): a raw DDS ping-pong between two processes (the baseline: what
// the transport and QoS cost on this machine) and BM_DdsLockstepStep, physics steps through the
// twin and control participants in separate processes under lockstep.
//
//   build/tests/bench/dds_bench                     # both, with the table of counters
//   build/tests/bench/dds_bench --benchmark_filter=PingPong
//
// The ping-pong peer is this binary itself, re-executed with --echo <domain> (it has its own
// main for that reason).
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "perch_msgs/DroneStatePubSubTypes.h"
#include "perch_msgs/RotorCommandPubSubTypes.h"
#include "twin/dds_endpoint.h"
#include "twin/dds_names.h"
#include "twin/dds_waiter.h"

namespace {

using namespace std::chrono_literals;
using perch::twin::DdsParticipant;
using perch::twin::DdsReader;
using perch::twin::DdsWaiter;
using perch::twin::DdsWriter;
using perch::twin::TakeResult;
using StatePST = perch_msgs::msg::dds_::DroneState_PubSubType;
using CommandPST = perch_msgs::msg::dds_::RotorCommand_PubSubType;

constexpr const char* kNs = "bench";

// The echo peer: answers every DroneState_ of step k with a RotorCommand_ of step k, until a
// state with step == UINT64_MAX arrives.
int run_echo(int domain) {
  DdsParticipant participant({domain, "perch_bench_echo"});
  DdsReader<StatePST> states(participant, perch::twin::set_topic(kNs, "drone_state"), "lockstep_reader");
  DdsWriter<CommandPST> commands(participant, perch::twin::set_topic(kNs, "rotor_command"), "lockstep_writer");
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
    DdsWriter<StatePST> states(participant, perch::twin::set_topic(kNs, "drone_state"), "lockstep_writer");
    DdsReader<CommandPST> commands(participant, perch::twin::set_topic(kNs, "rotor_command"), "lockstep_reader");
    DdsWaiter waiter;
    waiter.attach(commands.data_condition());
    waiter.attach(commands.events_condition());
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    while ((states.matched_readers() < 1 || commands.matched_writers() < 1) &&
           std::chrono::steady_clock::now() < deadline) {
      commands.events_condition().set_trigger_value(false);
      (void)waiter.wait(100ms);
    }
    if (states.matched_readers() < 1 || commands.matched_writers() < 1) {
      bench.SkipWithError("echo peer not discovered within 10 s");
    }
    perch_msgs::msg::dds_::DroneState_ state;
    state.rotor_speed_radps({400.0, 400.0, 400.0, 400.0});
    perch_msgs::msg::dds_::RotorCommand_ command;
    std::uint64_t k = 0;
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
        bench.SkipWithError("no answer within 2 s");
        break;
      }
      rtt_us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
      ++k;
    }
    state.step(UINT64_MAX);
    (void)states.write(state);
  }
  int status = 0;
  waitpid(echo, &status, 0);
  bench.counters["steps_per_s"] = benchmark::Counter(static_cast<double>(rtt_us.size()), benchmark::Counter::kIsRate);
  bench.counters["rtt_p50_us"] = percentile(rtt_us, 0.50);
  bench.counters["rtt_p99_us"] = percentile(rtt_us, 0.99);
}
BENCHMARK(BM_DdsPingPong)->Unit(benchmark::kMicrosecond)->MinTime(2.0)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::strcmp(argv[1], "--echo") == 0) return run_echo(std::atoi(argv[2]));
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
