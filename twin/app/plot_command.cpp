// `perch plot RUN_DIR`: training curves (success vs Q-function updates, one line per incline angle)
// from RUN_DIR/metrics.csv, as a PNG.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "twin/app/command.h"
#include "viewer/training_plot.h"

namespace {

namespace fs = std::filesystem;

struct PlotOptions {
  std::string run;
  std::string out;
  perch::viewer::PlotParams params;
};

void run_plot(const PlotOptions& o) {
  const perch::viewer::TrainingCurves curves = perch::viewer::read_metrics_csv(o.run);
  const fs::path out = !o.out.empty()            ? fs::path(o.out)
                       : fs::is_directory(o.run) ? fs::path(o.run) / "training_curves.png"
                                                 : fs::path(o.run).replace_extension(".png");
  const perch::viewer::Image img = perch::viewer::plot_training_curves(curves, o.params);
  perch::viewer::write_png(img, out);
  std::printf("wrote %s (%zu curves, %zu rows, up to %.0f Q-function updates)\n", out.c_str(), curves.angles_rad.size(),
              curves.q_updates.size(), curves.q_updates.back());
}

}  // namespace

namespace perch::twin {

CommandRun plot_command(CLI::App& sub) {
  auto o = std::make_shared<PlotOptions>();
  sub.add_option("RUN_DIR", o->run, "run directory holding metrics.csv, or a metrics CSV file")->required();
  sub.add_option("--out", o->out, "output PNG (default: RUN_DIR/training_curves.png)");
  sub.add_option("--width", o->params.width_px, "image width, px")->capture_default_str();
  sub.add_option("--height", o->params.height_px, "image height, px")->capture_default_str();
  sub.add_option("--title", o->params.title, "plot title")->capture_default_str();
  sub.footer("metrics.csv columns: q_updates, then success_<angle_rad> per angle (see docs/viewer.md).");
  return [o] {
    run_plot(*o);
    return 0;
  };
}

}  // namespace perch::twin
