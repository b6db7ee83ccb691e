// `perch drop`: the scripted feet-first touchdown of drop_scenario.h in the Bullet twin; prints
// the landing judge's verdict and metrics.
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "physics/airframe.h"
#include "physics/drop_scenario.h"
#include "physics/twin.h"
#include "twin/app/command.h"

namespace perch::physics {
namespace {

struct DropOptions {
  std::string airframe = "x500";
  double angle_rad = M_PI / 8.0;
  DropSpec spec;
  double plate_friction = SceneParams{}.plate_friction;
};

void run(const DropOptions& opt) {
  SceneParams scene;
  scene.plate_angle_rad = opt.angle_rad;
  scene.plate_friction = opt.plate_friction;
  Twin twin(load_airframe_by_name(opt.airframe), scene);
  const DropResult r = run_drop(twin, opt.spec);
  const JudgeReport& j = r.report;
  const PlateFrame plate = twin.plate();
  std::printf("perch drop: airframe %s, plate %.4f rad (%.1f deg), friction %.2f\n", opt.airframe.c_str(),
              opt.angle_rad, opt.angle_rad * 180.0 / M_PI, scene.plate_friction);
  std::printf("  start: feet %.3f m above the plate, %.3f m/s toward it, thrust %.2f x m g cos(angle)\n",
              opt.spec.height_m, opt.spec.speed_mps, opt.spec.thrust_fraction);
  std::printf("  start position [%.3f, %.3f, %.3f] m, plate centre [%.3f, %.3f, %.3f] m\n", r.plan.s0.p_WB_W.x(),
              r.plan.s0.p_WB_W.y(), r.plan.s0.p_WB_W.z(), plate.p_WP_W.x(), plate.p_WP_W.y(), plate.p_WP_W.z());
  std::printf("  planned touchdown at %.3f s, %.3f m/s along the normal\n", r.plan.planned_touchdown_time_s,
              r.plan.planned_touchdown_speed_mps);
  std::printf("verdict: %s (%s)\n", to_string(j.outcome), j.detail);
  if (j.touchdown_time_s >= 0.0) {
    std::printf("  touchdown time     %.3f s\n", j.touchdown_time_s);
    std::printf("  touchdown speed    %.3f m/s (limit %.2f), %.3f m/s along the normal\n", j.touchdown_speed_mps,
                twin.options().judge.max_touchdown_speed_mps, j.touchdown_normal_speed_mps);
    std::printf("  tilt error         %.4f rad (limit %.2f)\n", j.tilt_error_rad,
                twin.options().judge.max_touchdown_tilt_rad);
    std::printf("  touchdown offset   [%.3f, %.3f] m from the plate centre (plate frame)\n", j.touchdown_p_PB_P.x(),
                j.touchdown_p_PB_P.y());
  } else {
    std::printf("  no contact\n");
  }
  if (j.time_to_rest_s >= 0.0) std::printf("  time to rest       %.3f s after touchdown\n", j.time_to_rest_s);
  std::printf("  decided at         %.3f s after %llu steps of %.1f ms\n", j.end_time_s,
              static_cast<unsigned long long>(r.steps), twin.options().dt_s * 1e3);
}

}  // namespace
}  // namespace perch::physics

namespace perch::twin {

CommandRun drop_command(CLI::App& sub) {
  auto opt = std::make_shared<physics::DropOptions>();
  sub.add_option("--airframe", opt->airframe, "airframe name (a file physics/airframes/<name>.toml)")
      ->capture_default_str();
  sub.add_option("--angle", opt->angle_rad, "plate incline about +x_W, rad, |angle| < pi/2")
      ->capture_default_str()
      ->check(CLI::Range(-1.5707, 1.5707));
  sub.add_option("--height", opt->spec.height_m, "start clearance of the feet above the plate, m")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 10.0));
  sub.add_option("--speed", opt->spec.speed_mps, "initial speed toward the plate along its normal, m/s")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 20.0));
  sub.add_option("--thrust-fraction", opt->spec.thrust_fraction, "thrust / (m g cos angle) until touchdown, [0, 1)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.999999));
  sub.add_option("--friction", opt->plate_friction, "plate friction coefficient (rubber pad 1.2)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 10.0));
  return [opt] {
    physics::run(*opt);
    return 0;
  };
}

}  // namespace perch::twin
