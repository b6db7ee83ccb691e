// `perch demo`: the README's main job. Flies one landing with the shipped policy exactly as one
// episode of the landing benchmark (design.md §8) runs it — the policy flies, the motors are cut
// at the goal (the perch commit), the twin idles the motors after a feet-first touchdown, and
// the contact judge says what happened — then writes the episode file, a touchdown snapshot and
// a filmstrip.
//
// By default over DDS: `perch twin`, `perch control --setpoint policy` and
// `perch policy` run as three child processes under lockstep on one DDS domain, all flying the
// task config that trained the weights (airframe, rates, tilt limit, start); this process
// collects the twin's episode stream (twin/dds/episode_stream.h) and builds the episode from it.
// The same seed gives the same episode as `--in-process` (the libraries in this one process)
// bit for bit (tests/twin/participants/policy_participant_test.cpp).

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <random>
#include <string>

#include <CLI/CLI.hpp>

#include "physics/airframe.h"
#include "physics/data_dir.h"
#include "physics/landing_judge.h"
#include "policy/weight_file.h"
#include "training/landing_benchmark.h"
#include "training/landing_rules.h"
#include "training/landing_task.h"
#include "twin/app/child_process.h"
#include "twin/app/command.h"
#include "twin/dds/dds_convert.h"
#include "twin/dds/dds_names.h"
#include "twin/dds/dds_participant.h"
#include "twin/dds/dds_waiter.h"
#include "twin/dds/episode_stream.h"
#include "viewer/episode_file.h"
#include "viewer/episode_recorder.h"
#include "viewer/episode_view.h"
#include "viewer/filmstrip.h"
#include "viewer/image.h"

namespace perch::twin {
namespace {

namespace fs = std::filesystem;

// The shipped policy the demo flies: the one place that names it (its task config is found
// beside it as NAME.config.toml; the airframe comes from there).
const std::string kDemoWeights = (physics::data_dir() / "policy" / "models" / "landing_mlp_seed1.pnw").string();

struct DemoOptions {
  std::string weights = kDemoWeights;
  std::string config;             // task config; default: the one beside the weights
  double angle_rad = M_PI / 8.0;  // plate incline
  // The benchmark's first evaluation seed at this angle (design.md §8). The shipped policy lands at
  // π/8 and π/4 in 100 of its 100 benchmark episodes each, and never from 5π/16 on: `perch demo
  // --angle 0.9817` shows that failure (docs/results.md).
  long long seed = 20260101;
  std::string out_dir = "out/demo";
  bool render = true;
  bool in_process = false;   // the libraries in this process instead of DDS participants
  int domain_id = -1;        // DDS domain; < 0: drawn at random in 1..232
  double timeout_s = 120.0;  // DDS: give up on the episode after this, s
};

void save_png(const viewer::Image& image, const fs::path& file) {
  viewer::write_png(image, file);
  std::printf("  wrote %s (%d×%d)\n", file.c_str(), image.width, image.height);
}

void check_options(const DemoOptions& o) {
  if (!(o.angle_rad >= 0.0 && o.angle_rad < M_PI / 2)) {
    throw std::invalid_argument("--angle must be in [0, pi/2) rad, got " + std::to_string(o.angle_rad));
  }
  if (o.seed < 0) throw std::invalid_argument("--seed must be >= 0, got " + std::to_string(o.seed));
  if (o.domain_id > 232) throw std::invalid_argument("--domain must be in 0..232, got " + std::to_string(o.domain_id));
  if (!(o.timeout_s > 0)) throw std::invalid_argument("--timeout must be > 0 s, got " + std::to_string(o.timeout_s));
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec || !fs::is_directory(o.out_dir)) {
    throw std::runtime_error("cannot create output directory " + o.out_dir + (ec ? ": " + ec.message() : ""));
  }
}

// The verdict and the files, shared by both paths.
int report(const DemoOptions& o, bool goal_reached, const viewer::EpisodeRecord& episode,
           const physics::Airframe& airframe) {
  const viewer::EpisodeOutcome& judge = episode.outcome;
  std::printf("  goal reached (all tolerances, before contact): %s\n", goal_reached ? "yes" : "no");
  std::printf("  landing judge: %s\n", judge.result.c_str());
  if (judge.touchdown_speed_mps >= 0) {
    if (judge.touchdown_time_s >= 0)
      std::printf("  touchdown at t = %.2f s: ", judge.touchdown_time_s);
    else
      std::printf("  touchdown: ");
    std::printf("speed %.2f m/s, tilt error %.3f rad\n", judge.touchdown_speed_mps, judge.tilt_error_rad);
  }
  if (judge.result == "landed" && judge.time_to_rest_s >= 0)
    std::printf("  at rest after %.2f s\n", judge.time_to_rest_s);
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
  return goal_reached && judge.result == "landed" ? 0 : 3;
}

int run_in_process(const DemoOptions& o) {
  check_options(o);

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

  std::printf("perch demo (in-process): %s on a %.4f rad plate, policy %s, seed %lld\n", airframe.name.c_str(),
              o.angle_rad, o.weights.c_str(), o.seed);
  const training::BenchmarkEpisode result =
      training::run_benchmark_episode(task, config, actor, o.angle_rad, static_cast<std::uint64_t>(o.seed), record);
  return report(o, result.goal_reached, recorder->finish(task.twin()), airframe);
}

// A child of the demo and its output, printed line by line with a "[role] " prefix.
struct DemoChild {
  std::string role;
  std::unique_ptr<ChildProcess> child;
  std::string partial;

  void pump(bool flush = false) {
    (void)child->read_output(partial);
    std::size_t start = 0;
    for (std::size_t nl; (nl = partial.find('\n', start)) != std::string::npos; start = nl + 1) {
      std::printf("  [%s] %.*s\n", role.c_str(), static_cast<int>(nl - start), partial.data() + start);
    }
    partial.erase(0, start);
    if (flush && !partial.empty()) {
      std::printf("  [%s] %s\n", role.c_str(), partial.c_str());
      partial.clear();
    }
    std::fflush(stdout);
  }
};

// The episode file from the twin's stream: state k and the command applied from k to k+1 per
// step (rotor speeds are the commanded ones: the stream does not carry the measured ones).
viewer::EpisodeRecord episode_from_stream(const CollectedEpisode& e, const physics::Airframe& airframe,
                                          double angle_rad) {
  viewer::EpisodeRecord r;
  r.airframe = airframe.name;
  r.scene.plate_angle_rad = angle_rad;
  r.goal = viewer::plate_goal(r.scene, airframe);
  for (const EpisodeStepMsg& m : e.steps) {
    viewer::EpisodeStep s;
    s.time_s = m.time_s();
    s.state = body_state(m);
    s.rotor_speed_radps = m.rotor_speed_cmd_radps();
    s.in_contact = m.in_contact();
    r.steps.push_back(s);
  }
  const auto or_none = [](double v) { return std::isfinite(v) ? v : -1.0; };
  // The twin's outcome; its own failures (aborted, diverged, rejected_command) are no verdict.
  r.outcome.result = e.finished.outcome().to_string();
  for (const char* not_a_verdict : {"aborted", "diverged", "rejected_command", "safe_state"}) {
    if (r.outcome.result == not_a_verdict) r.outcome.result = "in_flight";
  }
  r.outcome.touchdown_speed_mps = or_none(e.finished.touchdown_speed_mps());
  // The event has no touchdown time: the first step in contact (the judge's "first contact").
  if (r.outcome.touchdown_speed_mps >= 0) {
    for (const viewer::EpisodeStep& s : r.steps) {
      if (s.in_contact) {
        r.outcome.touchdown_time_s = s.time_s;
        break;
      }
    }
  }
  r.outcome.tilt_error_rad = or_none(e.finished.tilt_error_rad());
  r.outcome.time_to_rest_s = or_none(e.finished.time_to_rest_s());
  return r;
}

// twin, control and policy as three children on `domain`, flying the task of the weights.
std::vector<DemoChild> start_participants(const DemoOptions& o, int domain, const std::string& ns) {
  char angle[64];
  std::snprintf(angle, sizeof angle, "%.17g", o.angle_rad);  // exact: the start is drawn at this angle
  const std::string perch = self_executable();
  const std::string d = std::to_string(domain);
  const std::vector<std::string> task_args = o.config.empty() ? std::vector<std::string>{"--task-of-weights", o.weights}
                                                              : std::vector<std::string>{"--task-config", o.config};
  std::vector<std::string> policy{perch, "policy", "--ns", ns, "--domain", d, "--weights", o.weights};
  if (!o.config.empty()) policy.insert(policy.end(), {"--task-config", o.config});
  std::vector<std::string> control{perch, "control", "--ns", ns, "--domain", d, "--setpoint", "policy"};
  control.insert(control.end(), task_args.begin(), task_args.end());
  std::vector<std::string> twin{perch,
                                "twin",
                                "--ns",
                                ns,
                                "--domain",
                                d,
                                "--episodes",
                                "1",
                                "--seed",
                                std::to_string(o.seed),
                                "--plate-angle",
                                angle,
                                "--expect-readers",
                                "2",
                                "--expect-trainers",
                                "1"};
  twin.insert(twin.end(), task_args.begin(), task_args.end());
  std::vector<DemoChild> children;
  children.push_back({"policy", std::make_unique<ChildProcess>(policy), {}});
  children.push_back({"control", std::make_unique<ChildProcess>(control), {}});
  children.push_back({"twin", std::make_unique<ChildProcess>(twin), {}});
  return children;
}

// Collects the twin's episode (the twin is the last child); stops early if it fails or on Ctrl-C.
// Every child is ended and its output printed before this returns; `twin_rc` is the twin's code.
std::optional<CollectedEpisode> collect_episode(EpisodeCollector& collector, std::vector<DemoChild>& children,
                                                const ShutdownSignal& shutdown, double timeout_s,
                                                std::optional<int>& twin_rc) {
  DemoChild& twin_child = children.back();
  std::optional<CollectedEpisode> episode;
  const auto deadline =
      std::chrono::steady_clock::now() +
      std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(timeout_s));
  while (!episode && !shutdown.requested() && std::chrono::steady_clock::now() < deadline) {
    for (auto& e : collector.poll(std::chrono::milliseconds(100))) episode = std::move(e);
    for (auto& c : children) c.pump();
    if (!twin_rc) twin_rc = twin_child.child->poll();
    if (twin_rc && *twin_rc != 0) break;
  }
  if (!episode && twin_rc && *twin_rc == 0) {  // finished: the last samples may still be in flight
    for (auto& e : collector.poll(std::chrono::seconds(2))) episode = std::move(e);
  }
  if (!twin_rc) twin_rc = twin_child.child->wait_for(std::chrono::seconds(episode ? 10 : 0));
  for (auto& c : children) {
    if (c.child->poll()) continue;
    (void)c.child->terminate();
  }
  for (auto& c : children) {
    c.partial += c.child->drain_output();
    c.pump(true);
  }
  return episode;
}

int run_over_dds(const DemoOptions& o) {
  check_options(o);
  training::TaskConfig task = training::task_config_for_weights(o.weights, o.config);
  task.tolerance = training::GoalTolerance{};  // the evaluation contract's tolerances
  const physics::Airframe airframe = physics::load_airframe_by_name(task.airframe);
  std::random_device entropy;
  const int domain = o.domain_id >= 0 ? o.domain_id : std::uniform_int_distribution<int>(1, 232)(entropy);
  const std::string ns = "demo";
  std::printf(
      "perch demo: %s on a %.4f rad plate, policy %s, seed %lld — over DDS (domain %d): twin, control and "
      "policy as separate processes, lockstep\n",
      airframe.name.c_str(), o.angle_rad, o.weights.c_str(), o.seed, domain);
  std::fflush(stdout);

  ShutdownSignal shutdown;  // before any DDS entity and child (children unblock the signals at exec)
  DdsParticipant dds({domain, "perch_demo", "viewer"});
  EpisodeCollector collector(dds, {ns});
  collector.attach_stop(shutdown.condition());
  std::vector<DemoChild> children = start_participants(o, domain, ns);
  std::optional<int> twin_rc;
  const std::optional<CollectedEpisode> episode = collect_episode(collector, children, shutdown, o.timeout_s, twin_rc);
  if (shutdown.requested()) {
    return 130;
  }
  if (!episode) {
    throw std::runtime_error(
        twin_rc ? "demo: the twin exited with code " + std::to_string(*twin_rc) + " before its episode was complete"
                : "demo: no complete episode within --timeout " + std::to_string(o.timeout_s) + " s");
  }

  // Goal reached in flight (training/landing_rules.h), from the streamed steps after the first;
  // any contact stands in for "camera touched or touched down", which the stream does not tell apart.
  const training::TaskEpisodeStart start =
      training::benchmark_episode_start(task, o.angle_rad, static_cast<std::uint64_t>(o.seed));
  training::GoalInFlight goal(task, start.goal);
  const bool contact_at_start = !episode->steps.empty() && episode->steps[0].in_contact();
  for (std::size_t k = 1; !contact_at_start && k < episode->steps.size() && !goal.reached(); ++k) {
    goal.observe(k, body_state(episode->steps[k]), episode->steps[k].in_contact());
  }
  const bool goal_reached = goal.reached();
  std::printf("perch demo: episode of %zu physics steps received over DDS\n", episode->steps.size());
  return report(o, goal_reached, episode_from_stream(*episode, airframe, o.angle_rad), airframe);
}

}  // namespace

CommandRun demo_command(CLI::App& sub) {
  auto o = std::make_shared<DemoOptions>();
  sub.add_option("--weights", o->weights, "actor weights file")->capture_default_str()->check(CLI::ExistingFile);
  sub.add_option("--task-config", o->config, "task config TOML (default: NAME.config.toml beside the weights)")
      ->check(CLI::ExistingFile);
  sub.add_option("--angle", o->angle_rad, "plate incline, rad")->capture_default_str();
  sub.add_option("--seed", o->seed, "episode seed (start pose)")->capture_default_str();
  sub.add_option("--out", o->out_dir, "output directory for episode.json, touchdown.png, filmstrip.png")
      ->capture_default_str();
  sub.add_flag("!--no-render", o->render, "skip the pictures");
  sub.add_flag("--in-process", o->in_process,
               "fly twin, controller and policy in this process (the libraries) instead of three DDS participants");
  sub.add_option("--domain", o->domain_id, "DDS domain id, 0..232 (default: drawn at random)");
  add_dds_options(sub);
  sub.add_option("--timeout", o->timeout_s, "DDS: give up on the episode after this, s")->capture_default_str();
  sub.footer("Exit code 0 when the landing succeeded (goal reached and judged landed), 3 otherwise.");
  return [o] { return o->in_process ? run_in_process(*o) : run_over_dds(*o); };
}

}  // namespace perch::twin
