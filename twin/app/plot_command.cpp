// `perch plot RUN_DIR`: training curves (success vs Q-function updates, one line per incline angle)
// from RUN_DIR/metrics.csv, as a PNG. `perch plot --bench DIR...`: the learning curves of
// `perch bench-rl` folders (mean ± std over seeds, one line per folder; viewer/bench_curves.h).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "twin/app/command.h"
#include "viewer/bench_curves.h"
#include "viewer/training_plot.h"

namespace {

namespace fs = std::filesystem;

struct PlotOptions {
  std::vector<std::string> runs;
  bool bench = false;
  std::string out;
  perch::viewer::PlotParams params;
};

void run_plot(const PlotOptions& o) {
  if (!o.bench && o.runs.size() != 1) {
    throw std::runtime_error("perch plot: one RUN_DIR (or --bench with bench-rl folders), got " +
                             std::to_string(o.runs.size()));
  }
  const fs::path first(o.runs.front());
  perch::viewer::TrainingCurves curves;
  if (o.bench) {
    curves = perch::viewer::read_bench_curves(std::vector<fs::path>(o.runs.begin(), o.runs.end()));
  } else {
    curves = perch::viewer::read_metrics_csv(first);
  }
  const fs::path out = !o.out.empty()            ? fs::path(o.out)
                       : fs::is_directory(first) ? first / (o.bench ? "learning_curves.png" : "training_curves.png")
                                                 : fs::path(first).replace_extension(".png");
  perch::viewer::PlotParams params = o.params;
  if (o.bench && params.title == perch::viewer::PlotParams{}.title)
    params.title = curves.y_label + " vs " + curves.x_label;
  const perch::viewer::Image img = perch::viewer::plot_training_curves(curves, params);
  perch::viewer::write_png(img, out);
  std::printf("wrote %s (%zu curves, %zu rows, up to %.0f %s)\n", out.c_str(), curves.success.size(),
              curves.q_updates.size(), curves.q_updates.back(), curves.x_label.c_str());
}

}  // namespace

namespace perch::twin {

CommandRun plot_command(CLI::App& sub) {
  auto o = std::make_shared<PlotOptions>();
  sub.add_option("RUN_DIR", o->runs,
                 "run directory holding metrics.csv, or a metrics CSV file (--bench: bench-rl folders)")
      ->required();
  sub.add_flag("--bench", o->bench, "plot perch bench-rl folders' learning curves (OUT/summary.json), one line each");
  sub.add_option("--out", o->out,
                 "output PNG (default: RUN_DIR/training_curves.png; --bench: the first folder's learning_curves.png)");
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
