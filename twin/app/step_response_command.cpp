// `perch step-response`: the closed-loop step-response table of docs/control.md.
#include <cstdio>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "control/geometric_controller.h"
#include "control/step_response.h"
#include "physics/airframe.h"
#include "twin/app/command.h"

namespace {

struct Options {
  std::vector<std::string> airframes{"x500", "crazyflie2"};
  std::vector<std::string> axes{"x", "y", "z", "yaw"};
  double step_m = 1.0;
  double yaw_step_rad = 0.5;
  double duration_s = 6.0;
  double band_m = 0.05;
  double band_rad = 0.05;
  double mass_scale = 1.0;
  double inertia_scale = 1.0;
};

void run(const Options& o) {
  // Load everything first so a bad name fails before any output.
  std::vector<perch::physics::Airframe> airframes;
  std::vector<perch::control::GeometricControllerParams> gains;
  for (const std::string& name : o.airframes) {
    airframes.push_back(perch::physics::load_airframe_by_name(name));
    gains.push_back(perch::control::load_controller_params_by_name(name));
  }
  std::printf(
      "Closed-loop step responses: geometric controller (control/gains/<airframe>.toml) + physics twin,\n"
      "2 ms steps, hover start at (0, 0, 2) m, twin mass x%.2f, inertia x%.2f (controller: nominal model).\n"
      "Settling: |error| stays within the band to the end of the run.\n\n",
      o.mass_scale, o.inertia_scale);
  std::printf(
      "| airframe | axis | step | rise 10-90 %% (s) | overshoot (%%) | settling (s) | band | final error | "
      "max cross-axis error (m) | max tilt (deg) |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  for (std::size_t a = 0; a < airframes.size(); ++a) {
    const std::string& name = o.airframes[a];
    for (const std::string& axis_name : o.axes) {
      perch::control::StepResponseSpec spec;
      spec.axis = perch::control::parse_step_axis(axis_name);
      const bool yaw = spec.axis == perch::control::StepAxis::kYaw;
      spec.step = yaw ? o.yaw_step_rad : o.step_m;
      spec.duration_s = o.duration_s;
      spec.settle_band = yaw ? o.band_rad : o.band_m;
      spec.mu.mass_scale = o.mass_scale;
      spec.mu.inertia_scale = Eigen::Vector3d::Constant(o.inertia_scale);
      const perch::control::StepResponseMetrics m = perch::control::measure_step_response(airframes[a], gains[a], spec);
      const char* unit = yaw ? "rad" : "m";
      std::printf("| %s | %s | %.2f %s | %.3f | %.1f | %s | %.2f %s | %.4f %s | %.4f | %.1f |\n", name.c_str(),
                  axis_name.c_str(), spec.step, unit, m.rise_time_s, m.overshoot_pct,
                  m.settled() ? std::to_string(m.settling_time_s).substr(0, 5).c_str() : "not settled",
                  spec.settle_band, unit, m.final_error, unit, m.max_cross_error_m, m.max_tilt_rad * 180.0 / M_PI);
    }
  }
}

}  // namespace

namespace perch::twin {

CommandRun step_response_command(CLI::App& sub) {
  auto o = std::make_shared<Options>();
  sub.add_option("--airframe", o->airframes, "Airframes (physics/airframes/<name>.toml), repeatable")
      ->capture_default_str();
  sub.add_option("--axis", o->axes, "Axes to step: x, y, z, yaw (repeatable)")
      ->capture_default_str()
      ->check(CLI::IsMember({"x", "y", "z", "yaw"}));
  sub.add_option("--step", o->step_m, "Position step size, m (non-zero)")->capture_default_str();
  sub.add_option("--yaw-step", o->yaw_step_rad, "Yaw step size, rad (non-zero)")->capture_default_str();
  sub.add_option("--duration", o->duration_s, "Simulated time after the step, s")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub.add_option("--band", o->band_m, "Settling band for position steps, m")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub.add_option("--yaw-band", o->band_rad, "Settling band for yaw steps, rad")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub.add_option("--mass-scale", o->mass_scale, "Twin mass x this (dynamics randomization), in [0.5, 2]")
      ->capture_default_str()
      ->check(CLI::Range(0.5, 2.0));
  sub.add_option("--inertia-scale", o->inertia_scale, "Twin inertia x this, in [0.5, 2]")
      ->capture_default_str()
      ->check(CLI::Range(0.5, 2.0));
  return [o] {
    if (o->step_m == 0.0) throw CLI::ValidationError("--step", "must be non-zero, got 0");
    if (o->yaw_step_rad == 0.0) throw CLI::ValidationError("--yaw-step", "must be non-zero, got 0");
    run(*o);
    return 0;
  };
}

}  // namespace perch::twin
