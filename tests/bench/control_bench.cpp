// Closed-loop cost (geometric controller + physics twin step) vs the bare twin step, in one binary
// (issue 3): BM_ClosedLoopStep = GeometricController::update (eq. 1.14–1.20 + allocation) +
// Twin::step, flying a 1 m step in y; BM_TwinStep = Twin::step alone with the hover command;
// BM_ControllerUpdate = the controller alone on a fixed state. Each iteration runs
// kStepsPerIteration steps from the same start.
//
//   build-*/tests/bench/control_bench [--benchmark_min_time=0.5s]
//
// Prints Google Benchmark's table, then steps/s and the closed-loop/bare ratio.
#include <cstdio>
#include <map>
#include <string>

#include <benchmark/benchmark.h>

#include "control/geometric_controller.h"
#include "physics/airframe.h"
#include "physics/rotor_model.h"
#include "physics/scene.h"
#include "physics/twin.h"

namespace perch::control {
namespace {

constexpr int kStepsPerIteration = 1000;

physics::RigidBodyState start_state() {
  physics::RigidBodyState s;
  s.p_WB_W = Eigen::Vector3d(0.0, 0.0, 2.0);
  return s;
}

PositionSetpoint step_setpoint() {
  PositionSetpoint sp;
  sp.p_des_W = Eigen::Vector3d(0.0, 1.0, 2.0);
  return sp;
}

void BM_TwinStep(benchmark::State& state) {
  const physics::Airframe airframe = physics::load_airframe_by_name("x500");
  physics::Twin twin(airframe, physics::SceneParams{});
  const Eigen::VectorXd hover = Eigen::VectorXd::Constant(4, physics::hover_rotor_speed_radps(airframe));
  for (auto _ : state) {
    twin.reset(start_state());
    for (int k = 0; k < kStepsPerIteration; ++k) benchmark::DoNotOptimize(twin.step(hover));
  }
  state.counters["steps/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * kStepsPerIteration, benchmark::Counter::kIsRate);
}

void BM_ClosedLoopStep(benchmark::State& state) {
  const physics::Airframe airframe = physics::load_airframe_by_name("x500");
  physics::Twin twin(airframe, physics::SceneParams{});
  GeometricController controller(airframe, load_controller_params_by_name("x500"));
  const PositionSetpoint sp = step_setpoint();
  const double dt = twin.options().dt_s;
  Eigen::VectorXd cmd = Eigen::VectorXd::Zero(4);
  for (auto _ : state) {
    twin.reset(start_state());
    controller.reset();
    for (int k = 0; k < kStepsPerIteration; ++k) {
      cmd = controller.update(twin.state(), sp, dt).rotor_speed_radps;
      benchmark::DoNotOptimize(twin.step(cmd));
    }
  }
  state.counters["steps/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * kStepsPerIteration, benchmark::Counter::kIsRate);
}

void BM_ControllerUpdate(benchmark::State& state) {
  const physics::Airframe airframe = physics::load_airframe_by_name("x500");
  GeometricController controller(airframe, load_controller_params_by_name("x500"));
  physics::RigidBodyState s = start_state();
  s.v_WB_W = Eigen::Vector3d(0.1, 0.5, -0.2);
  s.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d(1.0, 0.3, 0.1).normalized()));
  const PositionSetpoint sp = step_setpoint();
  for (auto _ : state) {
    for (int k = 0; k < kStepsPerIteration; ++k) {
      benchmark::DoNotOptimize(controller.update(s, sp, 0.002).rotor_speed_radps(0));
    }
  }
  state.counters["updates/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * kStepsPerIteration, benchmark::Counter::kIsRate);
}

BENCHMARK(BM_TwinStep)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ClosedLoopStep)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ControllerUpdate)->Unit(benchmark::kMicrosecond);

// Console table as usual, plus per-step CPU times for the ratio summary.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) {
      if (run.run_type != Run::RT_Iteration || run.iterations == 0) continue;
      per_step_s[run.benchmark_name()] =
          run.cpu_accumulated_time / static_cast<double>(run.iterations) / kStepsPerIteration;
    }
  }
  std::map<std::string, double> per_step_s;
};

}  // namespace
}  // namespace perch::control

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  perch::control::RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  const auto& t = reporter.per_step_s;
  if (!t.count("BM_TwinStep") || !t.count("BM_ClosedLoopStep") || !t.count("BM_ControllerUpdate")) return 0;
  std::printf("\nper-step CPU time of one thread\n%-22s %14s %12s\n", "", "steps/s", "vs twin");
  std::printf("%-22s %14.0f %11.2fx\n", "twin step (baseline)", 1.0 / t.at("BM_TwinStep"), 1.0);
  std::printf("%-22s %14.0f %11.2fx\n", "closed-loop step", 1.0 / t.at("BM_ClosedLoopStep"),
              t.at("BM_ClosedLoopStep") / t.at("BM_TwinStep"));
  std::printf("%-22s %14.0f %11.2fx\n", "controller update", 1.0 / t.at("BM_ControllerUpdate"),
              t.at("BM_ControllerUpdate") / t.at("BM_TwinStep"));
  return 0;
}
