// `perch demo`: the README's main job. Flies one landing on the default, embedded setup — the x500
// twin, the geometric controller and the shipped policy, all in this process — exactly as one
// episode of the landing benchmark (design.md §8) runs it: the policy flies until the first
// contact, the twin idles the motors after a feet-first touchdown, and the contact judge says
// what happened. Then it writes the episode file, a touchdown snapshot and a filmstrip.
//
// Partial (issue 6): the DDS version of this demo (twin + control + policy participants under
// `perch launch`) waits for the policy participant; this one runs the same libraries in-process.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "physics/airframe.h"
#include "physics/landing_judge.h"
#include "policy/weight_file.h"
#include "training/landing_benchmark.h"
#include "training/landing_task.h"
#include "twin/command_registry.h"
#include "viewer/episode_file.h"
#include "viewer/episode_recorder.h"
#include "viewer/episode_view.h"
#include "viewer/filmstrip.h"
#include "viewer/image.h"

namespace perch::twin {
namespace {

namespace fs = std::filesystem;

struct DemoOptions {
  std::string weights = std::string(PERCH_SOURCE_DIR) + "/policy/models/landing_mlp_seed1.pnw";
  std::string config;                  // task config; default: the one beside the weights
  double angle_rad = M_PI / 8.0;       // plate incline
  // Evaluation seed 20260106 (the benchmark's sixth at this angle) is one where the shipped policy
  // lands; it does so in only about 1 of 5 approaches at π/8 (docs/results.md), and the other
  // seeds show the failures honestly: `perch demo --seed 20260101` ends in a timeout.
  long long seed = 20260106;
  std::string out_dir = "out/demo";
  bool render = true;
};

void save_png(const viewer::Image& image, const fs::path& file) {
  viewer::write_png(image, file);
  std::printf("  wrote %s (%d×%d)\n", file.c_str(), image.width, image.height);
}

void run_demo(const DemoOptions& o) {
  if (!(o.angle_rad >= 0.0 && o.angle_rad < M_PI / 2)) {
    throw std::invalid_argument("--angle must be in [0, pi/2) rad, got " + std::to_string(o.angle_rad));
  }
  if (o.seed < 0) throw std::invalid_argument("--seed must be >= 0, got " + std::to_string(o.seed));
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec || !fs::is_directory(o.out_dir)) {
    throw std::runtime_error("cannot create output directory " + o.out_dir + (ec ? ": " + ec.message() : ""));
  }

  training::ActorSnapshot actor;
  actor.params = policy::read_weights(o.weights, actor.spec);
  training::TaskConfig config = training::task_config_for_weights(o.weights, o.config);
  config.tolerance = training::GoalTolerance{};  // the evaluation contract's tolerances

  training::LandingTask task(config, training::LandingTask::Mode::kBenchmark);
  const physics::Airframe& airframe = task.twin().airframe();
  std::unique_ptr<viewer::EpisodeRecorder> recorder;
  const auto record = [&](const training::LandingTask& t) {
    if (!recorder) {
      recorder = std::make_unique<viewer::EpisodeRecorder>(airframe.name, t.twin().scene(),
                                                           viewer::plate_goal(t.twin().scene(), airframe));
    }
    recorder->record(t.twin());
  };

  std::printf("perch demo: %s on a %.4f rad plate, policy %s, seed %lld\n", airframe.name.c_str(), o.angle_rad,
              o.weights.c_str(), o.seed);
  const training::BenchmarkEpisode result = training::run_benchmark_episode(
      task, config, actor, o.angle_rad, static_cast<std::uint64_t>(o.seed), record);
  const physics::JudgeReport& judge = result.report;

  std::printf("  goal reached (all tolerances, before contact): %s\n", result.goal_reached ? "yes" : "no");
  std::printf("  landing judge: %s\n", physics::to_string(judge.outcome));
  if (judge.touched_down) {
    std::printf("  touchdown at t = %.2f s: speed %.2f m/s, tilt error %.3f rad\n", judge.touchdown_time_s,
                judge.touchdown_speed_mps, judge.tilt_error_rad);
  }
  if (judge.outcome == physics::Outcome::kLanded) std::printf("  at rest after %.2f s\n", judge.time_to_rest_s);

  const viewer::EpisodeRecord episode = recorder->finish(task.twin());
  const fs::path out(o.out_dir);
  viewer::save_episode(episode, out / "episode.json");
  std::printf("  wrote %s (%zu steps)\n", (out / "episode.json").c_str(), episode.steps.size());
  if (o.render) {
    viewer::EpisodeView view(episode, airframe, viewer::RendererParams{});
    save_png(view.render_step(viewer::touchdown_step(episode).value_or(episode.steps.size() - 1)),
              out / "touchdown.png");
    save_png(viewer::render_filmstrip(episode, airframe, {320, 240, 4}, {}, 8, viewer::FilmstripParams{}),
              out / "filmstrip.png");
  }
  // The demo succeeds when the landing does (design.md §8: goal reached and judged landed).
  cli::command_exit_code() = result.goal_reached && judge.outcome == physics::Outcome::kLanded ? 0 : 3;
}

void setup(CLI::App& sub) {
  auto o = std::make_shared<DemoOptions>();
  sub.add_option("--weights", o->weights, "actor weights file")->capture_default_str()->check(CLI::ExistingFile);
  sub.add_option("--config", o->config, "task config TOML (default: NAME.config.toml beside the weights)")
      ->check(CLI::ExistingFile);
  sub.add_option("--angle", o->angle_rad, "plate incline, rad")->capture_default_str();
  sub.add_option("--seed", o->seed, "episode seed (start pose)")->capture_default_str();
  sub.add_option("--out", o->out_dir, "output directory for episode.json, touchdown.png, filmstrip.png")
      ->capture_default_str();
  sub.add_flag("!--no-render", o->render, "skip the pictures");
  sub.footer("Exit code 0 when the landing succeeded (goal reached and judged landed), 3 otherwise.");
  sub.callback([o] { run_demo(*o); });
}

const cli::CommandRegistrar kRegistrar{
    "demo", "Land once on the inclined camera with the shipped policy; print the verdict, write pictures", &setup};

}  // namespace
}  // namespace perch::twin
