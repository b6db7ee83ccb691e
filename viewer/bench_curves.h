#pragma once
// Learning curves of `perch bench-rl` runs (docs/rl-reference.md) for the training plot: each
// bench folder's summary.json holds the progress evaluations' mean and std over its seeds
// ("curve", keyed by q_updates or env_steps) and what they measure ("curve_y": eval_return_mean
// or eval_goal_rate). One folder is one curve, labelled by its folder name, drawn with its ± std.

#include <filesystem>
#include <vector>

#include "viewer/training_plot.h"

namespace perch::viewer {

/// Reads DIR/summary.json of every folder. The curves share one x (the union of their x values;
/// a curve missing one has a NaN there) and must measure the same thing with the same x key.
/// Rates are drawn in % of [0, 1]; returns over their own range. Throws std::runtime_error
/// naming the folder and the problem.
[[nodiscard]] TrainingCurves read_bench_curves(const std::vector<std::filesystem::path>& bench_dirs);

}  // namespace perch::viewer
