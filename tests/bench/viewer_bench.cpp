// Off-screen render cost of one 640×480 frame of the landing scene (issue 7): BM_RenderFrame with
// 4× MSAA (the viewer's default) and without, against BM_ClearReadback, the fixed cost of a frame
// (clear, MSAA resolve, glFinish, read back into an Image) measured in the same run.
//
// llvmpipe is pinned to the calling thread (LP_NUM_THREADS=0 unless already set), so frames/s are
// for one core; times are the whole process's CPU time (MeasureProcessCPUTime: any helper thread
// Mesa starts is counted too), which the shared machine's load does not inflate as it does wall time.
//
//   LP_NUM_THREADS=0 build-*/tests/bench/viewer_bench [--benchmark_min_time=0.5s]
//
// Prints Google Benchmark's table, then frames/s and the ratio to the clear-only baseline
// (target: BM_RenderFrame with MSAA ≥ 30 frames/s on one core).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>

#include <benchmark/benchmark.h>

#include "physics/airframe.h"
#include "physics/scene.h"
#include "viewer/episode_recorder.h"
#include "viewer/scene_renderer.h"

namespace perch::viewer {
namespace {

// A mid-approach frame: the π/8 scene, the x500 a metre out from the plate, a 2 s trail at 500 Hz.
RenderScene bench_scene() {
  physics::SceneParams params;
  params.plate_angle_rad = M_PI / 8;
  RenderScene s;
  s.primitives = physics::scene_primitives(params);
  s.airframe = physics::load_airframe_by_name("x500");
  const EpisodeGoal goal = plate_goal(params, s.airframe);
  s.goal_X_WB = goal_pose(goal.p_W, goal.z_W);
  for (int k = 0; k <= 1000; ++k) {
    const double f = k / 1000.0;
    s.trail_W.push_back(Eigen::Vector3d(0.0, 0.5 - 1.5 * f, 3.0 - 0.8 * f + 0.1 * std::sin(6 * f)));
  }
  s.drone.p_WB_W = s.trail_W.back();
  s.drone.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitX()));
  return s;
}

Camera bench_camera(const RenderScene& s) {
  std::vector<Eigen::Vector3d> points = s.trail_W;
  points.push_back(s.goal_X_WB->translation());
  points.push_back(s.goal_X_WB->translation() - Eigen::Vector3d(0, 0, 0.5));
  return frame_points(points, 640.0 / 480.0);
}

void BM_RenderFrame(benchmark::State& state) {
  SceneRenderer renderer(RendererParams{640, 480, static_cast<int>(state.range(0))});
  const RenderScene scene = bench_scene();
  const Camera camera = bench_camera(scene);
  benchmark::DoNotOptimize(renderer.render(scene, camera));  // compiles llvmpipe's shaders
  for (auto _ : state) benchmark::DoNotOptimize(renderer.render(scene, camera));
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.SetLabel(renderer.gl_renderer() + ", " + std::to_string(renderer.msaa_samples()) + " samples");
}

void BM_ClearReadback(benchmark::State& state) {
  SceneRenderer renderer(RendererParams{640, 480, static_cast<int>(state.range(0))});
  benchmark::DoNotOptimize(renderer.clear_only());
  for (auto _ : state) benchmark::DoNotOptimize(renderer.clear_only());
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

BENCHMARK(BM_RenderFrame)->Arg(4)->Arg(0)->ArgName("msaa")->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ClearReadback)->Arg(4)->Arg(0)->ArgName("msaa")->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond);

// Console table as usual, plus per-frame CPU times kept for the summary.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) {
      if (run.run_type != Run::RT_Iteration || run.iterations == 0) continue;
      per_frame_s[run.benchmark_name()] = run.cpu_accumulated_time / static_cast<double>(run.iterations);
    }
  }
  std::map<std::string, double> per_frame_s;
};

}  // namespace
}  // namespace perch::viewer

int main(int argc, char** argv) {
  // One core: llvmpipe rasterizes in the calling thread (respects a value already in the environment).
  setenv("LP_NUM_THREADS", "0", 0);
  benchmark::Initialize(&argc, argv);
  perch::viewer::RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  std::printf("\n640x480, LP_NUM_THREADS=%s, per-frame CPU time of the process\n%-6s %14s %16s %12s\n",
              std::getenv("LP_NUM_THREADS"), "msaa", "render fps", "clear-only fps", "render/clear");
  for (const char* msaa : {"4", "0"}) {
    const auto render = reporter.per_frame_s.find(std::string("BM_RenderFrame/msaa:") + msaa + "/process_time");
    const auto clear = reporter.per_frame_s.find(std::string("BM_ClearReadback/msaa:") + msaa + "/process_time");
    if (render == reporter.per_frame_s.end() || clear == reporter.per_frame_s.end()) continue;
    std::printf("%-6s %14.1f %16.1f %11.2fx\n", msaa, 1.0 / render->second, 1.0 / clear->second,
                render->second / clear->second);
  }
  const auto msaa4 = reporter.per_frame_s.find("BM_RenderFrame/msaa:4/process_time");
  const auto msaa0 = reporter.per_frame_s.find("BM_RenderFrame/msaa:0/process_time");
  if (msaa4 != reporter.per_frame_s.end() && msaa0 != reporter.per_frame_s.end()) {
    std::printf("MSAA 4x costs %.2fx the frame time of no MSAA\n", msaa4->second / msaa0->second);
  }
  std::printf("target: BM_RenderFrame/msaa:4 >= 30 frames/s on one core\n");
  return 0;
}
