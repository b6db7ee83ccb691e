// Physics twin step cost vs a bare Bullet step of the same world, in one binary (issue 2):
// BM_TwinStep = rotor model + drag + gyroscopic term + Bullet step + state read + contact scan +
// landing judge; BM_BareBulletStep = stepSimulation of the same BulletWorld alone. Two scenes:
// flying high above everything, and resting on the π/8 plate (four live foot contacts).
// Each iteration runs kStepsPerIteration steps from the same start, so both see the same states.
//
//   build-*/tests/bench/physics_bench [--benchmark_min_time=0.5s]
//
// Prints Google Benchmark's table, then steps/s and the twin/bare cost ratio (target: twin
// ≥ 500k steps/s on one core and ≤ 1.5× bare).
#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include <benchmark/benchmark.h>
#include <btBulletDynamicsCommon.h>

#include "physics/bullet_world.h"
#include "physics/drop_scenario.h"
#include "physics/rotor_model.h"
#include "physics/twin.h"

namespace perch::physics {
namespace {

constexpr int kStepsPerIteration = 1000;

enum Scene : int64_t { kFlying = 0, kResting = 1 };

SceneParams bench_scene() {
  SceneParams s;
  s.plate_angle_rad = M_PI / 8;
  return s;
}

// The start state of a scene: high in the air, or already resting on the plate (the end of a
// scripted drop, settled).
RigidBodyState start_state(Twin& twin, int64_t scene) {
  if (scene == kFlying) {
    RigidBodyState s;
    s.p_WB_W = Eigen::Vector3d(0.0, 0.0, 30.0);
    return s;
  }
  const DropResult r = run_drop(twin, DropSpec{});
  if (r.report.outcome != Outcome::kLanded) std::fprintf(stderr, "physics_bench: drop did not land\n");
  return r.final_state;
}

void BM_TwinStep(benchmark::State& state) {
  Twin twin(load_airframe_by_name("x500"), bench_scene());
  const RigidBodyState s0 = start_state(twin, state.range(0));
  const Eigen::VectorXd hover = Eigen::VectorXd::Constant(4, hover_rotor_speed_radps(twin.airframe()));
  const Eigen::VectorXd idle = Eigen::VectorXd::Zero(4);
  const Eigen::VectorXd& cmd = state.range(0) == kFlying ? hover : idle;
  for (auto _ : state) {
    twin.reset(s0, {}, cmd);
    for (int k = 0; k < kStepsPerIteration; ++k) benchmark::DoNotOptimize(twin.step(cmd));
  }
  state.counters["steps/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * kStepsPerIteration, benchmark::Counter::kIsRate);
}

void BM_BareBulletStep(benchmark::State& state) {
  Twin twin(load_airframe_by_name("x500"), bench_scene());
  const RigidBodyState s0 = start_state(twin, state.range(0));
  BulletWorld& world = twin.bullet_world();
  const double dt = twin.options().dt_s;
  for (auto _ : state) {
    world.set_drone_state(s0);
    for (int k = 0; k < kStepsPerIteration; ++k) world.world().stepSimulation(dt, 0);
    benchmark::DoNotOptimize(world.drone().getWorldTransform().getOrigin().z());
  }
  state.counters["steps/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * kStepsPerIteration, benchmark::Counter::kIsRate);
}

BENCHMARK(BM_TwinStep)->Arg(kFlying)->Arg(kResting)->ArgName("resting")->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BareBulletStep)->Arg(kFlying)->Arg(kResting)->ArgName("resting")->Unit(benchmark::kMicrosecond);

// Console table as usual, plus the per-step times kept for the ratio summary.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) {
      if (run.run_type != Run::RT_Iteration || run.iterations == 0) continue;
      // CPU time of this thread: the shared machine's load inflates wall time, not this.
      const double seconds_per_step =
          run.cpu_accumulated_time / static_cast<double>(run.iterations) / kStepsPerIteration;
      per_step_s[run.benchmark_name()] = seconds_per_step;
    }
  }
  std::map<std::string, double> per_step_s;
};

}  // namespace
}  // namespace perch::physics

int main(int argc, char** argv) {
  using perch::physics::RatioReporter;
  benchmark::Initialize(&argc, argv);
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  std::printf("\nper-step CPU time of one thread\n%-10s %16s %16s %10s\n", "scene", "twin steps/s", "bare steps/s",
              "twin/bare");
  for (const char* scene : {"0", "1"}) {
    const auto twin = reporter.per_step_s.find(std::string("BM_TwinStep/resting:") + scene);
    const auto bare = reporter.per_step_s.find(std::string("BM_BareBulletStep/resting:") + scene);
    if (twin == reporter.per_step_s.end() || bare == reporter.per_step_s.end()) continue;
    std::printf("%-10s %16.0f %16.0f %9.2fx\n", scene[0] == '0' ? "flying" : "resting", 1.0 / twin->second,
                1.0 / bare->second, twin->second / bare->second);
  }
  std::printf("target: twin >= 500000 steps/s on one core, twin/bare <= 1.50x\n");
  return 0;
}
