// `perch view`: renders a recorded episode (or a freshly simulated scripted drop) off-screen with
// OSMesa: touchdown snapshot, snapshots at given times or every N steps, and a filmstrip. With
// --live it subscribes to a running twin's drone state instead and snapshots each touchdown; that
// DDS glue lives only here, in the executable (perch_viewer itself knows nothing of DDS).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include "perch_msgs/DroneStatePubSubTypes.h"
#include "perch_msgs/LandingGoalPubSubTypes.h"

#include "physics/airframe.h"
#include "physics/drop_scenario.h"
#include "physics/twin.h"
#include "twin/app/command.h"
#include "twin/dds/dds_convert.h"
#include "twin/dds/dds_endpoint.h"
#include "twin/dds/dds_names.h"
#include "twin/dds/dds_participant.h"
#include "twin/dds/dds_waiter.h"
#include "viewer/animation.h"
#include "viewer/episode_file.h"
#include "viewer/episode_recorder.h"
#include "viewer/episode_view.h"
#include "viewer/filmstrip.h"

namespace {

namespace fs = std::filesystem;
using namespace perch;

struct ViewOptions {
  std::string episode_file;
  std::optional<double> drop_angle_rad;
  std::string airframe;
  std::string out_dir = "view";
  bool at_touchdown = false;
  std::vector<double> at_times_s;
  int every = 0;
  bool filmstrip = false;
  bool animation = false;
  double animation_fps = 25.0;
  int frames = 8;
  int columns = 4;
  int width = 640;
  int height = 480;
  int msaa = 4;
  std::vector<double> eye, target;
  std::optional<double> fov_deg;
  bool live = false;
  std::string ns = "twin0";
  int domain = 0;
  int count = 1;
  double timeout_s = 0.0;
};

Eigen::Vector3d vec3(const std::vector<double>& v, const char* name) {
  if (v.size() != 3) throw std::invalid_argument(std::string("--") + name + " needs 3 numbers (x y z, m)");
  return {v[0], v[1], v[2]};
}

// A scripted drop (physics/drop_scenario.h, default DropSpec) simulated in the twin: run_drop's
// loop with a recorder keeping every 5th physics step (10 ms at the default 2 ms step).
viewer::EpisodeRecord simulate_drop(const physics::Airframe& airframe, double angle_rad) {
  physics::SceneParams scene;
  scene.plate_angle_rad = angle_rad;
  physics::Twin twin(airframe, scene);
  const physics::DropSpec spec;
  const physics::DropPlan plan = physics::plan_drop(twin, spec);
  twin.reset(plan.s0, twin.dynamics(), plan.rotor_speed_radps);
  viewer::EpisodeRecorder recorder(airframe.name, scene, viewer::plate_goal(scene, airframe), 5);
  recorder.record(twin);
  const double t_end = std::min(plan.planned_touchdown_time_s + spec.settle_time_s, twin.options().time_limit_s);
  physics::StepStatus status = physics::StepStatus::kRunning;
  while (status == physics::StepStatus::kRunning && twin.time_s() < t_end - 1e-9) {
    status = twin.step(plan.rotor_speed_radps);
    recorder.record(twin);
  }
  return recorder.finish(twin);
}

void write(const viewer::Image& img, const fs::path& file) {
  viewer::write_png(img, file);
  std::printf("wrote %s (%d×%d)\n", file.c_str(), img.width, img.height);
}

// Live: follow rt/<ns>/perch/drone_state (best-effort telemetry reader, so a slow render never
// holds the twin back) and the latched landing goal (plate angle, goal pose); on the first
// in-contact sample of each episode, render the touchdown snapshot with the trail seen so far.
void run_live(const ViewOptions& o, const fs::path& out, const viewer::CameraOverride& camera) {
  namespace msg = perch_msgs::msg::dds_;
  twin::ShutdownSignal shutdown;  // before any DDS entity, so every thread blocks the signals
  twin::DdsParticipantOptions dds_options;
  dds_options.domain_id = o.domain;
  dds_options.name = "perch_view_" + o.ns;
  dds_options.role = "viewer";
  twin::DdsParticipant dds(dds_options);
  twin::DdsReader<msg::DroneState_PubSubType> states(dds, twin::set_topic(o.ns, twin::kDroneStateTopic),
                                                     "telemetry_reader");
  twin::DdsReader<msg::LandingGoal_PubSubType> goals(dds, twin::set_topic(o.ns, twin::kLandingGoalTopic),
                                                     "latched_reader");
  twin::DdsWaiter waiter;
  waiter.attach(states.data_condition());
  waiter.attach(goals.data_condition());
  waiter.attach(shutdown.condition());

  const physics::Airframe airframe = physics::load_airframe_by_name(o.airframe.empty() ? "x500" : o.airframe);
  viewer::EpisodeRecord episode;
  episode.airframe = airframe.name;
  std::optional<std::uint64_t> episode_id;
  bool snapped = false;
  int written = 0;
  std::printf("perch view: listening on %s (domain %d)\n", twin::set_topic(o.ns, twin::kDroneStateTopic).c_str(),
              o.domain);
  std::fflush(stdout);
  const auto start = std::chrono::steady_clock::now();
  while (!shutdown.requested() && written < o.count) {
    if (o.timeout_s > 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() > o.timeout_s) {
      throw std::runtime_error("--live: no touchdown within --timeout " + std::to_string(o.timeout_s) + " s (" +
                               std::to_string(written) + " of " + std::to_string(o.count) + " snapshots)");
    }
    (void)waiter.wait(std::chrono::milliseconds(100));
    msg::LandingGoal_ g;
    while (goals.take(g) == twin::TakeResult::kSample) {
      episode.scene.plate_angle_rad = g.plate_angle_rad();
      episode.goal.p_W = Eigen::Vector3d(g.p_W()[0], g.p_W()[1], g.p_W()[2]);
      episode.goal.z_W = Eigen::Vector3d(g.z_axis_W()[0], g.z_axis_W()[1], g.z_axis_W()[2]).normalized();
    }
    msg::DroneState_ m;
    while (states.take(m) == twin::TakeResult::kSample) {
      if (const std::string bad = twin::check(m, airframe.rotors.size()); !bad.empty()) {
        spdlog::warn("perch view: dropped a drone_state sample: {}", bad);
        continue;
      }
      if (!episode_id || *episode_id != m.episode_id()) {
        episode_id = m.episode_id();
        episode.steps.clear();
        snapped = false;
      }
      viewer::EpisodeStep st;
      st.time_s = m.time_s();
      st.state = twin::body_state(m);
      st.rotor_speed_radps.assign(m.rotor_speed_radps().begin(), m.rotor_speed_radps().end());
      st.in_contact = m.in_contact();
      if (!episode.steps.empty() && st.time_s < episode.steps.back().time_s) continue;  // reordered: skip
      episode.steps.push_back(std::move(st));
      if (episode.steps.back().in_contact && !snapped && written < o.count) {
        episode.outcome.result = "in_flight";
        viewer::EpisodeView view(episode, airframe, {o.width, o.height, o.msaa}, camera);
        const fs::path file = out / ("live_" + o.ns + "_episode" + std::to_string(*episode_id) + "_touchdown.png");
        write(view.render_step(episode.steps.size() - 1), file);
        std::fflush(stdout);
        snapped = true;
        ++written;
      }
    }
  }
}

void check_options(const ViewOptions& o) {
  if (int(!o.episode_file.empty()) + int(o.drop_angle_rad.has_value()) + int(o.live) != 1) {
    throw std::invalid_argument("give exactly one of --episode FILE, --drop ANGLE_RAD or --live");
  }
  if (!(o.animation_fps >= 1.0 && o.animation_fps <= 50.0)) {
    throw std::invalid_argument("--animation-fps must be in [1, 50], got " + std::to_string(o.animation_fps));
  }
  if (o.count < 1) throw std::invalid_argument("--count must be ≥ 1, got " + std::to_string(o.count));
  if (o.timeout_s < 0) throw std::invalid_argument("--timeout must be ≥ 0 s, got " + std::to_string(o.timeout_s));
  if (o.every < 0) throw std::invalid_argument("--every must be ≥ 1 step, got " + std::to_string(o.every));
  if (o.frames < 1) throw std::invalid_argument("--frames must be ≥ 1, got " + std::to_string(o.frames));
  if (o.columns < 1) throw std::invalid_argument("--columns must be ≥ 1, got " + std::to_string(o.columns));
  if (o.fov_deg && !(*o.fov_deg > 0 && *o.fov_deg < 180)) {
    throw std::invalid_argument("--fov-deg must be in (0, 180), got " + std::to_string(*o.fov_deg));
  }
}

// Snapshots: at touchdown, at the given times, every N steps.
void write_snapshots(const ViewOptions& o, const viewer::EpisodeRecord& episode, const physics::Airframe& airframe,
                     const viewer::CameraOverride& camera, bool at_touchdown, const fs::path& out) {
  viewer::EpisodeView view(episode, airframe, {o.width, o.height, o.msaa}, camera);
  if (at_touchdown) {
    const auto td = viewer::touchdown_step(episode);
    if (!td) std::fprintf(stderr, "perch view: the drone never touched anything; snapshot of the last step\n");
    write(view.render_step(td.value_or(episode.steps.size() - 1)), out / "touchdown.png");
  }
  for (const double t : o.at_times_s) {
    char name[64];
    std::snprintf(name, sizeof name, "t_%.3f.png", t);
    write(view.render_step(viewer::step_at_time(episode, t)), out / name);
  }
  if (o.every > 0) {
    for (std::size_t k = 0; k < episode.steps.size(); k += static_cast<std::size_t>(o.every)) {
      char name[64];
      std::snprintf(name, sizeof name, "step_%06zu.png", k);
      write(view.render_step(k), out / name);
    }
  }
}

// Real time at animation_fps: one frame per 1/fps s of episode time, at most kMaxFrames (longer
// episodes play faster), half-size frames to keep the file small.
void write_animation(const ViewOptions& o, const viewer::EpisodeRecord& episode, const physics::Airframe& airframe,
                     const viewer::CameraOverride& camera, const fs::path& out) {
  constexpr std::size_t kMaxFrames = 250;
  const double duration_s = episode.steps.back().time_s - episode.steps.front().time_s;
  const std::size_t n =
      std::clamp<std::size_t>(static_cast<std::size_t>(duration_s * o.animation_fps) + 1, 1, kMaxFrames);
  viewer::EpisodeView view(episode, airframe, {std::max(16, o.width / 2), std::max(16, o.height / 2), o.msaa}, camera);
  std::vector<viewer::Image> frames;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = episode.steps.front().time_s + (n > 1 ? duration_s * i / (n - 1) : 0.0);
    frames.push_back(view.render_step(viewer::step_at_time(episode, t)));
  }
  const fs::path file = out / "animation.png";
  viewer::write_apng(frames, 1.0 / o.animation_fps, file);
  std::printf("wrote %s (APNG, %zu frames at %.0f fps)\n", file.c_str(), frames.size(), o.animation_fps);
}

void run_view(const ViewOptions& o) {
  check_options(o);
  // The output directory first, so a bad path fails before any rendering.
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec || !fs::is_directory(o.out_dir)) {
    throw std::runtime_error("cannot create output directory " + o.out_dir + (ec ? ": " + ec.message() : ""));
  }
  viewer::CameraOverride camera;
  if (!o.eye.empty()) camera.eye_W = vec3(o.eye, "eye");
  if (!o.target.empty()) camera.target_W = vec3(o.target, "target");
  if (o.fov_deg) camera.fov_y_rad = *o.fov_deg * M_PI / 180.0;
  if (o.live) {
    run_live(o, o.out_dir, camera);
    return;
  }

  viewer::EpisodeRecord episode;
  physics::Airframe airframe;
  if (o.drop_angle_rad) {
    airframe = physics::load_airframe_by_name(o.airframe.empty() ? "x500" : o.airframe);
    episode = simulate_drop(airframe, *o.drop_angle_rad);
    const fs::path file = fs::path(o.out_dir) / "episode.json";
    viewer::save_episode(episode, file);
    std::printf("wrote %s (%zu steps, outcome %s)\n", file.c_str(), episode.steps.size(),
                episode.outcome.result.c_str());
  } else {
    episode = viewer::load_episode(o.episode_file);
    airframe = physics::load_airframe_by_name(o.airframe.empty() ? episode.airframe : o.airframe);
  }

  const bool any_output = o.at_touchdown || !o.at_times_s.empty() || o.every > 0 || o.filmstrip || o.animation;
  const bool at_touchdown = o.at_touchdown || !any_output;
  const fs::path out(o.out_dir);
  if (at_touchdown || !o.at_times_s.empty() || o.every > 0)
    write_snapshots(o, episode, airframe, camera, at_touchdown, out);
  if (o.filmstrip || !any_output) {
    // Half-size frames keep an 8-frame sheet near 1300 px wide at the default 640×480.
    viewer::FilmstripParams fp;
    fp.columns = o.columns;
    fp.label_scale = o.width >= 640 ? 2 : 1;
    write(viewer::render_filmstrip(episode, airframe, {std::max(16, o.width / 2), std::max(16, o.height / 2), o.msaa},
                                   camera, o.frames, fp),
          out / "filmstrip.png");
  }
  if (o.animation) write_animation(o, episode, airframe, camera, out);
}

}  // namespace

namespace perch::twin {

CommandRun view_command(CLI::App& sub) {
  auto o = std::make_shared<ViewOptions>();
  sub.add_option("--episode", o->episode_file, "episode file to view (JSON, see docs/viewer.md)");
  sub.add_option("--drop", o->drop_angle_rad,
                 "instead of a file: simulate `perch drop` on a plate inclined by this angle (rad) and view it; "
                 "the episode is saved as OUT/episode.json");
  sub.add_option("--airframe", o->airframe, "airframe name; default: the episode's (x500 for --drop)");
  sub.add_option("--out", o->out_dir, "output directory (created if missing)")->capture_default_str();
  sub.add_flag("--at-touchdown", o->at_touchdown, "snapshot at the first contact: OUT/touchdown.png");
  sub.add_option("--at-time", o->at_times_s, "snapshot at this episode time, s (repeatable): OUT/t_<T>.png");
  sub.add_option("--every", o->every, "snapshot every N recorded steps: OUT/step_<k>.png");
  sub.add_flag("--filmstrip", o->filmstrip, "contact sheet of the approach with time stamps: OUT/filmstrip.png");
  sub.add_flag("--animation", o->animation, "animated PNG (APNG) of the episode in real time: OUT/animation.png");
  sub.add_option("--animation-fps", o->animation_fps, "APNG frame rate, 1–50 /s")->capture_default_str();
  sub.add_option("--frames", o->frames, "filmstrip frames (the touchdown is always one)")->capture_default_str();
  sub.add_option("--columns", o->columns, "filmstrip frames per row")->capture_default_str();
  sub.add_option("--width", o->width, "snapshot width, px (filmstrip frames are half)")->capture_default_str();
  sub.add_option("--height", o->height, "snapshot height, px")->capture_default_str();
  sub.add_option("--msaa", o->msaa, "multisample count: 0 (off), 2 or 4")->capture_default_str();
  sub.add_option("--eye", o->eye, "camera position x y z in W, m (default: framed automatically)")->expected(3);
  sub.add_option("--target", o->target, "camera look-at point x y z in W, m")->expected(3);
  sub.add_option("--fov-deg", o->fov_deg, "vertical field of view, degrees");
  sub.add_flag("--live", o->live,
               "follow a running twin over DDS and snapshot each touchdown: "
               "OUT/live_<ns>_episode<id>_touchdown.png");
  sub.add_option("--ns", o->ns, "--live: namespace of the twin set (topics rt/<ns>/perch/...)")->capture_default_str();
  sub.add_option("--domain", o->domain, "--live: DDS domain id")->capture_default_str();
  add_dds_options(sub);
  sub.add_option("--count", o->count, "--live: stop after this many touchdown snapshots")->capture_default_str();
  sub.add_option("--timeout", o->timeout_s, "--live: give up (exit 1) after this many seconds; 0 = wait forever")
      ->capture_default_str();
  sub.footer(
      "With no output flag, writes touchdown.png and filmstrip.png.\n"
      "Example: perch view --drop 0.3927 --out view   (π/8 incline)");
  return [o] {
    run_view(*o);
    return 0;
  };
}

}  // namespace perch::twin
